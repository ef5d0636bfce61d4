#pragma once
/// @file mailbox.hpp
/// The hand-over between one producer thread (a stage worker or a DDS listener) and one consumer
/// (a stage worker), by pointer, lock-free:
///  - kLatest: one atomic pointer; a new message replaces an untaken one (counted as dropped).
///    The real-time rule "at each tick take the newest input".
///  - kQueue: an SPSC ring of pointers, for streams where every message matters (cell
///    measurements, map tiles, windowed map updates). A full ring drops and counts (an error:
///    the consumer is not keeping up), it never blocks the producer.
/// A mailbox may name a WakeSignal (set up before the graph runs): every delivery notifies it, so
/// a consumer released by input (SchedulerConfig::release = kInput) wakes without polling.

#include <atomic>
#include <cstdint>
#include <memory>

#include "divnav/dataflow/message_pool.hpp"
#include "divnav/runtime/spsc_ring.hpp"
#include "divnav/runtime/stage_health.hpp"
#include "divnav/runtime/wake_signal.hpp"

namespace divnav::dataflow {

enum class Delivery : std::uint8_t { kLatest, kQueue };

inline constexpr std::size_t kQueueCapacity = 4096;

template <typename T>
class Mailbox {
 public:
  /// A kQueue mailbox owns its ring (kQueueCapacity pointers, 32 KiB); a kLatest one has none.
  explicit Mailbox(Delivery delivery)
      : delivery_(delivery),
        queue_(delivery == Delivery::kQueue ? std::make_unique<Ring>() : nullptr) {}
  ~Mailbox() {
    // Teardown: neither side runs any more, so the order of these operations is free.
    if (PoolSlot<T>* p = latest_.exchange(nullptr, std::memory_order_relaxed)) release(p);
    PoolSlot<T>* q = nullptr;
    while (queue_ && queue_->tryPop(q)) release(q);
  }
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  Delivery delivery() const noexcept { return delivery_; }
  /// Set-up only (before the producer runs): the signal every delivery notifies and the consumer
  /// stage's health, which counts kLatest messages replaced before they were taken (either may
  /// be null).
  void setConsumer(runtime::WakeSignal* wake, runtime::StageHealth* health) noexcept {
    wake_ = wake;
    health_ = health;
  }

  /// Producer side. Takes one new reference on `slot`. Returns false if a message was lost
  /// (kLatest: an untaken one was replaced; kQueue: the ring was full).
  bool deliver(PoolSlot<T>* slot) noexcept {
    const bool kept = place(slot);
    // After the hand-over: the consumer woken by this notify finds the message (the exchange or
    // ring push above is a release the consumer's take() acquires).
    if (wake_ != nullptr) wake_->notify();
    return kept;
  }

  /// Consumer side: the newest (kLatest) or the oldest queued (kQueue) message; empty if none.
  MessageRef<T> take() noexcept {
    if (delivery_ == Delivery::kLatest) {
      // acq_rel: acquire sees the contents the producer's exchange released; release orders
      // this side's earlier work before the slot leaves the mailbox.
      return MessageRef<T>(latest_.exchange(nullptr, std::memory_order_acq_rel));
    }
    PoolSlot<T>* p = nullptr;
    if (queue_->tryPop(p)) return MessageRef<T>(p);  // the ring's pop acquires the push
    return MessageRef<T>();
  }

  // relaxed: statistics, read for health; they order nothing.
  std::uint64_t delivered() const noexcept { return delivered_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  static void release(PoolSlot<T>* p) noexcept { releaseSlot(p); }

  bool place(PoolSlot<T>* slot) noexcept {
    // relaxed: the producer already holds a reference, so the count cannot reach zero meanwhile;
    // the hand-over below publishes the slot.
    slot->refs.fetch_add(1, std::memory_order_relaxed);
    delivered_.fetch_add(1, std::memory_order_relaxed);  // relaxed: a statistic
    if (delivery_ == Delivery::kLatest) {
      // acq_rel: release publishes the message's contents to the consumer's exchange (acquire);
      // acquire makes the consumer's earlier reads of a replaced slot happen-before its release.
      PoolSlot<T>* old = latest_.exchange(slot, std::memory_order_acq_rel);
      if (old == nullptr) return true;
      release(old);
      if (health_ != nullptr) health_->addDropped(1);
    } else {
      if (queue_->tryPush(slot)) return true;  // the ring's push releases the slot's contents
      release(slot);
    }
    dropped_.fetch_add(1, std::memory_order_relaxed);  // relaxed: a statistic
    return false;
  }

  Delivery delivery_;
  runtime::WakeSignal* wake_ = nullptr;
  runtime::StageHealth* health_ = nullptr;
  using Ring = runtime::SpscRing<PoolSlot<T>*, kQueueCapacity>;
  /// kLatest: the untaken newest message; atomic because producer and consumer both exchange it.
  std::atomic<PoolSlot<T>*> latest_{nullptr};
  std::unique_ptr<Ring> queue_;  ///< kQueue only (set up once; the ring is the SPSC hand-over).
  /// Counters written by the producer, read by health reports on other threads: atomic so the
  /// reads are not data races; relaxed everywhere (statistics).
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace divnav::dataflow
