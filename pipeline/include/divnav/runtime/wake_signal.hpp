#pragma once
/// @file wake_signal.hpp
/// Wakes a sleeping consumer thread when a producer hands it input, without a lock: a 32-bit
/// event counter that producers increment and the consumer sleeps on (a Linux futex). A producer
/// makes a system call only while the consumer actually sleeps; otherwise notify() is two atomic
/// operations. Used to release a stage by the arrival of its inputs (fixed_rate_scheduler.hpp,
/// SchedulerConfig::release) and to wake the DDS send thread (stages/bridge).

#include <atomic>
#include <cstdint>

namespace divnav::runtime {

/// Thread safety: notify() from any number of threads (a stage's mailboxes, a bridge's receive
/// thread); current() and waitChangedUntilNs() from the one consumer thread.
class WakeSignal {
 public:
  WakeSignal() = default;
  WakeSignal(const WakeSignal&) = delete;
  WakeSignal& operator=(const WakeSignal&) = delete;

  /// Producer: counts one event and wakes the consumer if it sleeps. Lock-free, never blocks.
  void notify() noexcept;

  /// Consumer: the event count now. Everything a producer wrote before its notify() is visible
  /// to the consumer once this returns the incremented value (acquire).
  std::uint32_t current() const noexcept { return count_.load(std::memory_order_acquire); }

  /// Consumer: sleeps while the count equals `seen`, until CLOCK_MONOTONIC reaches deadline_ns
  /// or `stop` (may be null) becomes true (checked at least every 20 ms, since a signal handler
  /// sets it without notifying). Returns true if the count changed.
  bool waitChangedUntilNs(std::uint32_t seen, std::int64_t deadline_ns,
                          const std::atomic<bool>* stop) noexcept;

 private:
  // Both counters use seq_cst: notify() writes count_ then reads sleepers_, the consumer writes
  // sleepers_ then reads count_ (a Dekker pair). With a total order at least one side sees the
  // other's write, so either the producer wakes a sleeper or the consumer sees the new count
  // before it sleeps; the futex itself re-checks count_ == seen in the kernel.
  std::atomic<std::uint32_t> count_{0};
  std::atomic<std::uint32_t> sleepers_{0};
};

}  // namespace divnav::runtime
