#include "divnav/runtime/fixed_rate_scheduler.hpp"

#include <string>

#include "divnav/runtime/wake_signal.hpp"

namespace divnav::runtime {

namespace {
constexpr std::int64_t kMinPeriodNs = 1'000'000;            // 1 ms
constexpr std::int64_t kMaxPeriodNs = 3'600'000'000'000LL;  // 1 h

/// floor(a / b) for b > 0 and any sign of a.
std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && (a < 0)) --q;
  return q;
}
}  // namespace

const char* releaseName(Release r) noexcept {
  switch (r) {
    case Release::kTimer:
      return "timer";
    case Release::kInput:
      return "input";
  }
  return "unknown";
}

Status SchedulerConfig::validate() const {
  if (period_ns < kMinPeriodNs || period_ns > kMaxPeriodNs) {
    return Status(ErrorCode::kInvalidArgument,
                  "scheduler period " + std::to_string(period_ns) +
                      " ns: must be between 1 ms and 1 h (default 625 ms = 1.6 Hz)");
  }
  if (phase_ns < 0 || phase_ns >= period_ns) {
    return Status(ErrorCode::kInvalidArgument, "scheduler phase " + std::to_string(phase_ns) +
                                                   " ns: must be in [0, period " +
                                                   std::to_string(period_ns) + " ns)");
  }
  if (min_period_ns < 0 || min_period_ns > period_ns) {
    return Status(ErrorCode::kInvalidArgument,
                  "scheduler min_period " + std::to_string(min_period_ns) +
                      " ns: must be in [0, period " + std::to_string(period_ns) + " ns]");
  }
  if (release != Release::kTimer && release != Release::kInput) {
    return Status(ErrorCode::kInvalidArgument, "scheduler release: timer or input");
  }
  return Status::ok();
}

FixedRateScheduler::FixedRateScheduler(Clock& clock, const SchedulerConfig& config,
                                       StageHealth* health, WakeSignal* wake)
    : clock_(clock), config_(config), health_(health), wake_(wake) {
  if (health_ != nullptr) health_->setPeriodNs(config_.period_ns);
}

std::int64_t FixedRateScheduler::gridAtOrAfter(std::int64_t t_ns) const noexcept {
  // k = ceil((t - phase) / period)
  const std::int64_t k = -floorDiv(-(t_ns - config_.phase_ns), config_.period_ns);
  return config_.phase_ns + k * config_.period_ns;
}

std::optional<Tick> FixedRateScheduler::waitNextTick(const std::atomic<bool>* stop) {
  if (config_.release == Release::kInput && wake_ != nullptr) return waitInput(stop);
  return waitTimer(stop);
}

std::optional<Tick> FixedRateScheduler::waitTimer(const std::atomic<bool>* stop) {
  if (!started_) {
    next_ns_ = gridAtOrAfter(clock_.nowNs());
    started_ = true;
  }
  if (!clock_.sleepUntilNs(next_ns_, stop)) return std::nullopt;
  const std::int64_t woke = clock_.nowNs();
  // Woke late by more than a period (process stopped, machine overloaded): the grid points in
  // between are skipped too, never run as a backlog.
  if (woke - next_ns_ >= config_.period_ns) {
    const std::int64_t late_ticks = floorDiv(woke - next_ns_, config_.period_ns);
    next_ns_ += late_ticks * config_.period_ns;
    pending_skipped_ += static_cast<std::uint64_t>(late_ticks);
  }
  if (pending_skipped_ > 0) {
    skipped_ += pending_skipped_;
    if (health_ != nullptr) health_->addSkipped(pending_skipped_);
  }
  Tick tick;
  tick.index = static_cast<std::uint64_t>(floorDiv(next_ns_ - config_.phase_ns, config_.period_ns));
  tick.scheduled_ns = next_ns_;
  tick.woke_ns = woke;
  tick.skipped_before = pending_skipped_;
  pending_skipped_ = 0;
  current_woke_ns_ = woke;
  return tick;
}

std::optional<Tick> FixedRateScheduler::waitInput(const std::atomic<bool>* stop) {
  Tick tick;
  if (!started_) {
    started_ = true;
    current_woke_ns_ = clock_.nowNs();
    seen_ = wake_->current();
    tick.scheduled_ns = current_woke_ns_;
    tick.woke_ns = current_woke_ns_;
    tick.index = input_ticks_++;
    return tick;
  }
  const std::int64_t last = current_woke_ns_;
  const std::int64_t earliest = last + config_.min_period_ns;
  const std::int64_t idle = last + config_.period_ns;
  for (;;) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) return std::nullopt;
    const std::int64_t now = clock_.nowNs();
    if (wake_->current() != seen_) {
      if (now >= earliest) {
        tick.by_input = true;
        tick.scheduled_ns = now;
        break;
      }
      if (!clock_.sleepUntilNs(earliest, stop)) return std::nullopt;  // input waits for the rate
      continue;
    }
    if (now >= idle) {
      tick.scheduled_ns = idle;
      break;
    }
    if (!clock_.waitSignalUntilNs(*wake_, seen_, idle, stop)) return std::nullopt;
  }
  // The count at the tick start: input delivered while the tick works releases the next one.
  seen_ = wake_->current();
  current_woke_ns_ = clock_.nowNs();
  tick.woke_ns = current_woke_ns_;
  tick.index = input_ticks_++;
  return tick;
}

void FixedRateScheduler::finishTick() {
  const std::int64_t now = clock_.nowNs();
  const std::int64_t work = now - current_woke_ns_;
  if (health_ != nullptr) health_->recordTick(work);
  if (work > config_.period_ns) {
    ++overruns_;
    if (health_ != nullptr) health_->addOverruns(1);
  }
  if (config_.release == Release::kInput && wake_ != nullptr) return;
  // The next tick is the first grid point after the current one that is not in the past.
  std::int64_t next = next_ns_ + config_.period_ns;
  if (next < now) {
    const std::int64_t candidate = gridAtOrAfter(now);
    pending_skipped_ += static_cast<std::uint64_t>((candidate - next) / config_.period_ns);
    next = candidate;
  }
  next_ns_ = next;
}

}  // namespace divnav::runtime
