#pragma once
/// @file fixed_rate_scheduler.hpp
/// The tick loop of a stage, in one of two release modes (SchedulerConfig::release):
///  - kTimer: tick k at phase + k * period on the clock's time line; a tick whose time has passed
///    when the previous work finishes is skipped and counted (never run late).
///  - kInput: released by the arrival of input (a WakeSignal its mailboxes notify), at most once
///    per min_period, and at least once per period without input (an idle tick). Latency then
///    follows the compute instead of hand-set phases; a burst of inputs during the work releases
///    one tick after it (latest-value inputs coalesce; never a backlog).
/// In both modes a tick whose work takes longer than the period is counted as an overrun.

#include <atomic>
#include <cstdint>
#include <optional>

#include "divnav/core/status.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/stage_health.hpp"

namespace divnav::runtime {

class WakeSignal;

enum class Release : std::uint8_t { kTimer, kInput };
const char* releaseName(Release r) noexcept;

struct SchedulerConfig {
  std::int64_t period_ns = 625'000'000;  ///< 1.6 Hz, the paper's map update rate
  /// Offset of this stage's ticks: ticks are at phase_ns + k * period_ns on the clock (absolute, so
  /// stages in different processes on one host share the grid). 0 <= phase_ns < period_ns.
  std::int64_t phase_ns = 0;
  Release release = Release::kTimer;
  /// kInput only: the least time between two tick starts (0: as soon as input arrives).
  std::int64_t min_period_ns = 0;

  /// kInvalidArgument unless 1 ms <= period_ns <= 1 h, 0 <= phase_ns < period_ns and
  /// 0 <= min_period_ns <= period_ns.
  Status validate() const;
};

struct Tick {
  std::uint64_t index = 0;           ///< k of this tick (absolute: (t - phase) / period)
  std::int64_t scheduled_ns = 0;     ///< phase + k * period
  std::int64_t woke_ns = 0;          ///< clock time when the tick was handed out
  std::uint64_t skipped_before = 0;  ///< grid points skipped since the previous tick (kTimer)
  bool by_input = false;             ///< kInput: released by input (false: an idle tick)
};

/// NOT thread safe: one worker thread drives it. The clock must outlive it.
class FixedRateScheduler {
 public:
  /// `config` must be valid (check validate() first); `health` may be null; `wake` is required
  /// for Release::kInput (the signal the stage's input mailboxes notify) and unused otherwise.
  FixedRateScheduler(Clock& clock, const SchedulerConfig& config, StageHealth* health = nullptr,
                     WakeSignal* wake = nullptr);

  /// Sleeps until the next tick and returns it; nullopt if `stop` became true first.
  /// kTimer: the first tick is the first grid point at or after the time of the first call.
  /// kInput: the first tick runs at once.
  std::optional<Tick> waitNextTick(const std::atomic<bool>* stop);

  /// Call when the work of the tick just returned is done: records its processing time and
  /// decides the next tick. kTimer: every grid point strictly before now is skipped and counted;
  /// a tick exactly at now is still run. Work longer than the period counts as an overrun.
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
  std::uint64_t skipped() const noexcept { return skipped_; }
  const SchedulerConfig& config() const noexcept { return config_; }

 private:
  /// First grid point >= t_ns.
  std::int64_t gridAtOrAfter(std::int64_t t_ns) const noexcept;
  std::optional<Tick> waitTimer(const std::atomic<bool>* stop);
  std::optional<Tick> waitInput(const std::atomic<bool>* stop);

  Clock& clock_;
  SchedulerConfig config_;
  StageHealth* health_;
  WakeSignal* wake_;
  bool started_ = false;
  std::uint32_t seen_ = 0;         ///< kInput: the signal's count at the last tick start
  std::uint64_t input_ticks_ = 0;  ///< kInput: ticks handed out
  std::int64_t next_ns_ = 0;
  std::int64_t current_woke_ns_ = 0;
  std::uint64_t pending_skipped_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace divnav::runtime
