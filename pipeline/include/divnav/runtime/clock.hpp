#pragma once
/// @file clock.hpp
/// Injectable time source for the stage runtime: the real monotonic clock, a manual clock driven by
/// another thread (tests), and a simulated clock that jumps instead of sleeping
/// (faster-than-real-time deterministic simulation).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace divnav::runtime {

class WakeSignal;

/// CLOCK_MONOTONIC in nanoseconds: the same clock in every process of one host, so stamps taken
/// in one process (message headers) can be compared in another.
std::int64_t monotonicNowNs() noexcept;

/// Nanoseconds on some monotonic time line. All periods and stamps in the runtime use it.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time, ns. Thread safe in every implementation.
  virtual std::int64_t nowNs() const = 0;
  /// Blocks until nowNs() >= t_ns or `stop` (may be null) becomes true. Returns false if it
  /// returned because of `stop`. Thread safe.
  virtual bool sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) = 0;
  /// Blocks until `signal` counts an event after `seen` (WakeSignal::current()), nowNs() >= t_ns,
  /// or `stop` becomes true. Returns false only because of `stop`. The consumer thread of
  /// `signal` only.
  virtual bool waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                                 const std::atomic<bool>* stop) = 0;
};

/// CLOCK_MONOTONIC (std::chrono::steady_clock). Sleeps in slices of at most kStopPollNs so a stop
/// request (set from a signal handler, which cannot notify a condition variable) is seen quickly.
class SteadyClock final : public Clock {
 public:
  static constexpr std::int64_t kStopPollNs = 20'000'000;  // 20 ms
  std::int64_t nowNs() const override;
  bool sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) override;
  /// A futex wait on the signal (no polling), in slices of kStopPollNs for the stop flag.
  bool waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                         const std::atomic<bool>* stop) override;
};

/// Time moves only when a caller calls advanceNs/setNs; sleepers wake when it passes their
/// deadline. For multi-threaded tests. Thread safe.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  std::int64_t nowNs() const override;
  bool sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) override;
  /// Re-checks the signal every 1 ms of real time (a producer cannot notify this clock's
  /// condition variable) and on every advance.
  bool waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                         const std::atomic<bool>* stop) override;
  void advanceNs(std::int64_t delta_ns);
  /// Sets the time; a value earlier than now is ignored (the clock is monotonic).
  void setNs(std::int64_t t_ns);
  /// Wakes sleepers so they re-check their stop flag.
  void wakeAll();
  /// Number of threads blocked in sleepUntilNs (lets a test advance only once a sleeper waits).
  int sleepers() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::int64_t now_ns_;
  int sleepers_ = 0;
};

/// Sleeping jumps the time forward at once: a single-threaded loop runs as fast as it computes,
/// and tick times are exactly those of a real-time run. Work can "take time" by advanceNs.
/// Thread safe (atomic), but meant for one driving thread.
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  std::int64_t nowNs() const override;
  bool sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) override;
  /// Returns at once: the signal has changed, or time jumps to t_ns (nothing else runs meanwhile).
  bool waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                         const std::atomic<bool>* stop) override;
  void advanceNs(std::int64_t delta_ns);

 private:
  std::atomic<std::int64_t> now_ns_;
};

}  // namespace divnav::runtime
