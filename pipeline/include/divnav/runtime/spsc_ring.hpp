#pragma once
/// @file spsc_ring.hpp
/// Bounded wait-free single-producer single-consumer ring (a FIFO channel between two threads).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace divnav::runtime {

/// Cache line size used to keep the producer's and the consumer's indices apart (no false sharing).
inline constexpr std::size_t kCacheLineBytes = 64;

/// A FIFO of at most Capacity elements between exactly one producer thread and one consumer thread.
/// All Capacity slots are allocated (default-constructed) by the constructor; push and pop never
/// allocate, block or spin (wait-free): a full ring refuses the push, an empty ring refuses the
/// pop.
///
/// Indices are free-running 64-bit counters (never wrap in practice): size = tail - head.
/// Thread safety: tryPush/full from the producer only; tryPop/empty from the consumer only;
/// capacity() from anyone. sizeApprox() from either (a snapshot).
template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 1, "SpscRing needs at least one slot");
  static_assert(std::is_default_constructible_v<T>, "slots are default-constructed up front");
  static_assert(std::is_move_assignable_v<T>, "elements are moved in and out of slots");

 public:
  SpscRing() : slots_(std::make_unique<T[]>(Capacity)) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  static constexpr std::size_t capacity() noexcept { return Capacity; }

  /// Producer only. false (and `value` untouched) if the ring is full.
  template <typename U>
  bool tryPush(U&& value) noexcept(std::is_nothrow_assignable_v<T&, U&&>) {
    // relaxed: tail_ is written only by this (the producer) thread.
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ == Capacity) {
      // acquire: pairs with the consumer's release store of head_ in tryPop, so the consumer's
      // move out of the slot we are about to overwrite happens-before our write to it.
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ == Capacity) return false;
    }
    slots_[tail % Capacity] = std::forward<U>(value);
    // release: publishes the slot write above; pairs with the consumer's acquire load of tail_.
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Consumer only. false (and `out` untouched) if the ring is empty.
  bool tryPop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    // relaxed: head_ is written only by this (the consumer) thread.
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      // acquire: pairs with the producer's release store of tail_ in tryPush, so the producer's
      // write of the slot happens-before our read of it.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    out = std::move(slots_[head % Capacity]);
    // release: our move out of the slot happens-before the producer reuses it (its acquire of
    // head_).
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer only: whether a pop would fail right now.
  bool empty() const noexcept {
    // acquire: same pairing as in tryPop (a true "not empty" means the slot is readable).
    return head_.load(std::memory_order_relaxed) == tail_.load(std::memory_order_acquire);
  }

  /// Any thread: element count at some instant during the call (monitoring only).
  std::size_t sizeApprox() const noexcept {
    // acquire on both: a consistent-enough snapshot; head never passes tail, clamp anyway.
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    return tail > head ? static_cast<std::size_t>(tail - head) : 0;
  }

 private:
  std::unique_ptr<T[]> slots_;
  // Consumer's line: its index and its cached copy of the producer's index.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> head_{0};
  std::uint64_t tail_cache_ = 0;  // consumer-private
  // Producer's line.
  alignas(kCacheLineBytes) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t head_cache_ = 0;  // producer-private
};

}  // namespace divnav::runtime
