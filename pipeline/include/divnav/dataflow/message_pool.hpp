#pragma once
/// @file message_pool.hpp
/// Reference-counted message buffers that move between stages by pointer. One producer thread per
/// pool acquires slots; any thread releases them. A slot's T keeps its vectors' capacity when it
/// is recycled, so a warmed-up pipeline does not allocate (house rule: no steady-state heap use).

#include <atomic>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace divnav::dataflow {

template <typename T>
struct PoolSlot {
  T value{};
  /// References held: atomic because the producer, every consumer that holds the message and
  /// the pool's acquire() (which looks for 0) touch it from different threads.
  std::atomic<int> refs{0};
};

/// Set in refs by a pool destroyed while the slot is still referenced: the last reference frees
/// it. So a stage may outlive the bus whose messages it holds (teardown order does not matter).
inline constexpr int kOrphanedSlot = 1 << 30;

/// Drops one reference to `slot`, freeing an orphaned slot with its last reference.
template <typename T>
void releaseSlot(PoolSlot<T>* slot) noexcept {
  // acq_rel: release orders this holder's reads of the message before the count drops (the
  // producer may then rewrite it); acquire, for the last reference of an orphaned slot, orders
  // every other holder's release before the delete.
  if (slot->refs.fetch_sub(1, std::memory_order_acq_rel) == kOrphanedSlot + 1) delete slot;
}

/// A shared, read-only reference to a published message. Move-only; releases on destruction.
template <typename T>
class MessageRef {
 public:
  MessageRef() = default;
  explicit MessageRef(PoolSlot<T>* slot) noexcept : slot_(slot) {}  // adopts one reference
  ~MessageRef() { reset(); }
  MessageRef(const MessageRef&) = delete;
  MessageRef& operator=(const MessageRef&) = delete;
  MessageRef(MessageRef&& o) noexcept : slot_(std::exchange(o.slot_, nullptr)) {}
  MessageRef& operator=(MessageRef&& o) noexcept {
    if (this != &o) {
      reset();
      slot_ = std::exchange(o.slot_, nullptr);
    }
    return *this;
  }
  explicit operator bool() const noexcept { return slot_ != nullptr; }
  const T& operator*() const noexcept { return slot_->value; }
  const T* operator->() const noexcept { return &slot_->value; }
  const T* get() const noexcept { return slot_ != nullptr ? &slot_->value : nullptr; }
  void reset() noexcept {
    if (slot_ != nullptr) releaseSlot(slot_);
    slot_ = nullptr;
  }
  /// A second reference to the same message (no copy). Thread safe like any reference.
  MessageRef share() const noexcept {
    // relaxed: this reference already keeps the count above zero; the message is immutable.
    if (slot_ != nullptr) slot_->refs.fetch_add(1, std::memory_order_relaxed);
    return MessageRef(slot_);
  }

 private:
  PoolSlot<T>* slot_ = nullptr;
};

/// Slots are created on demand up to max_slots and never freed while the pool lives. acquire()
/// must be called from one thread only (the topic's producer); references are released from any.
template <typename T>
class MessagePool {
 public:
  explicit MessagePool(std::size_t max_slots = 64) : max_slots_(max_slots) {
    slots_.reserve(max_slots);
  }
  MessagePool(const MessagePool&) = delete;
  MessagePool& operator=(const MessagePool&) = delete;
  ~MessagePool() {
    for (auto& s : slots_) {
      // Still referenced: hand the slot over to its last reference. acq_rel: a holder releasing
      // now sees the orphan mark, or this sees its release (and frees the slot below).
      if (s->refs.fetch_add(kOrphanedSlot, std::memory_order_acq_rel) != 0) (void)s.release();
    }
  }

  /// A free slot with refs == 1 (the caller's), or nullptr if all max_slots are in use. Prefers
  /// recycling (round robin) over growing, so buffers stay warm.
  PoolSlot<T>* acquire() {
    const std::size_t n = slots_.size();
    for (std::size_t k = 0; k < n; ++k) {
      PoolSlot<T>* s = slots_[(next_ + k) % n].get();
      // acquire: pairs with the last holder's release in releaseSlot(), so its reads of the old
      // message happen-before the producer rewrites the slot.
      if (s->refs.load(std::memory_order_acquire) == 0) {
        s->refs.store(1, std::memory_order_relaxed);  // only the producer moves a slot off 0
        next_ = (next_ + k + 1) % n;
        return s;
      }
    }
    if (n >= max_slots_) return nullptr;
    slots_.push_back(std::make_unique<PoolSlot<T>>());
    slots_.back()->refs.store(1, std::memory_order_relaxed);
    return slots_.back().get();
  }

  /// Set-up only (before the producer runs): raises the slot limit.
  void raiseMaxSlots(std::size_t max_slots) {
    if (max_slots > max_slots_) {
      max_slots_ = max_slots;
      slots_.reserve(max_slots);
    }
  }

  std::size_t slotCount() const noexcept { return slots_.size(); }
  std::size_t maxSlots() const noexcept { return max_slots_; }

 private:
  std::size_t max_slots_;
  std::vector<std::unique_ptr<PoolSlot<T>>> slots_;
  std::size_t next_ = 0;
};

}  // namespace divnav::dataflow
