#pragma once
/// @file fixed_rate_scheduler.hpp
/// Fixed-rate tick loop of a stage: tick k at phase + k * period on the clock's time line; a tick
/// whose time has passed when the previous work finishes is skipped and counted (never run late).

#include <atomic>
#include <cstdint>
#include <optional>

#include "divnav/core/status.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/stage_health.hpp"

namespace divnav::runtime {

struct SchedulerConfig {
  std::int64_t period_ns = 625'000'000;  ///< 1.6 Hz, the paper's map update rate
  /// Offset of this stage's ticks: ticks are at phase_ns + k * period_ns on the clock (absolute, so
  /// stages in different processes on one host share the grid). 0 <= phase_ns < period_ns.
  std::int64_t phase_ns = 0;

  /// kInvalidArgument unless 1 ms <= period_ns <= 1 h and 0 <= phase_ns < period_ns.
  Status validate() const;
};

struct Tick {
  std::uint64_t index = 0;           ///< k of this tick (absolute: (t - phase) / period)
  std::int64_t scheduled_ns = 0;     ///< phase + k * period
  std::int64_t woke_ns = 0;          ///< clock time when the tick was handed out
  std::uint64_t skipped_before = 0;  ///< ticks skipped since the previous one (overruns)
};

/// NOT thread safe: one worker thread drives it. The clock must outlive it.
class FixedRateScheduler {
 public:
  /// `config` must be valid (check validate() first); `health` may be null.
  FixedRateScheduler(Clock& clock, const SchedulerConfig& config, StageHealth* health = nullptr);

  /// Sleeps until the next tick and returns it; nullopt if `stop` became true first.
  /// The first tick is the first grid point at or after the time of the first call.
  std::optional<Tick> waitNextTick(const std::atomic<bool>* stop);

  /// Call when the work of the tick just returned is done: records its processing time and
  /// decides the next tick. Every grid point strictly before now is skipped and counted as an
  /// overrun; a tick exactly at now is still run.
  void finishTick();

  /// Runs work(const Tick&) once per tick until `stop`. Returns the number of ticks run.
  template <typename Work>
  std::uint64_t run(Work&& work, const std::atomic<bool>* stop) {
    std::uint64_t ran = 0;
    while (auto tick = waitNextTick(stop)) {
      work(*tick);
      finishTick();
      ++ran;
    }
    return ran;
  }

  std::uint64_t overruns() const noexcept { return overruns_; }
  const SchedulerConfig& config() const noexcept { return config_; }

 private:
  /// First grid point >= t_ns.
  std::int64_t gridAtOrAfter(std::int64_t t_ns) const noexcept;

  Clock& clock_;
  SchedulerConfig config_;
  StageHealth* health_;
  bool started_ = false;
  std::int64_t next_ns_ = 0;
  std::int64_t current_woke_ns_ = 0;
  std::uint64_t pending_skipped_ = 0;
  std::uint64_t overruns_ = 0;
};

}  // namespace divnav::runtime
