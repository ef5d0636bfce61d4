#pragma once
/// @file mailbox.hpp
/// The hand-over between one producer thread (a stage worker or a DDS listener) and one consumer
/// (a stage worker), by pointer, lock-free:
///  - kLatest: one atomic pointer; a new message replaces an untaken one (counted as dropped).
///    The real-time rule "at each tick take the newest input".
///  - kQueue: an SPSC ring of pointers, for streams where every message matters (cell
///    measurements, map tiles, windowed map updates). A full ring drops and counts (an error:
///    the consumer is not keeping up), it never blocks the producer.

#include <atomic>
#include <cstdint>

#include "divnav/dataflow/message_pool.hpp"
#include "divnav/runtime/spsc_ring.hpp"

namespace divnav::dataflow {

enum class Delivery : std::uint8_t { kLatest, kQueue };

inline constexpr std::size_t kQueueCapacity = 4096;

template <typename T>
class Mailbox {
 public:
  explicit Mailbox(Delivery delivery) : delivery_(delivery) {}
  ~Mailbox() {
    if (PoolSlot<T>* p = latest_.exchange(nullptr)) release(p);
    PoolSlot<T>* q = nullptr;
    while (queue_.tryPop(q)) release(q);
  }
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  Delivery delivery() const noexcept { return delivery_; }

  /// Producer side. Takes one new reference on `slot`. Returns false if a message was lost
  /// (kLatest: an untaken one was replaced; kQueue: the ring was full).
  bool deliver(PoolSlot<T>* slot) noexcept {
    slot->refs.fetch_add(1, std::memory_order_relaxed);
    delivered_.fetch_add(1, std::memory_order_relaxed);
    if (delivery_ == Delivery::kLatest) {
      PoolSlot<T>* old = latest_.exchange(slot, std::memory_order_acq_rel);
      if (old == nullptr) return true;
      release(old);
    } else {
      if (queue_.tryPush(slot)) return true;
      release(slot);
    }
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// Consumer side: the newest (kLatest) or the oldest queued (kQueue) message; empty if none.
  MessageRef<T> take() noexcept {
    if (delivery_ == Delivery::kLatest) {
      return MessageRef<T>(latest_.exchange(nullptr, std::memory_order_acq_rel));
    }
    PoolSlot<T>* p = nullptr;
    if (queue_.tryPop(p)) return MessageRef<T>(p);
    return MessageRef<T>();
  }

  std::uint64_t delivered() const noexcept { return delivered_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  static void release(PoolSlot<T>* p) noexcept { releaseSlot(p); }

  Delivery delivery_;
  std::atomic<PoolSlot<T>*> latest_{nullptr};
  runtime::SpscRing<PoolSlot<T>*, kQueueCapacity> queue_;
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace divnav::dataflow
