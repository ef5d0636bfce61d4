#include "divnav/runtime/fixed_rate_scheduler.hpp"

#include <string>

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
  return Status::ok();
}

FixedRateScheduler::FixedRateScheduler(Clock& clock, const SchedulerConfig& config,
                                       StageHealth* health)
    : clock_(clock), config_(config), health_(health) {
  if (health_ != nullptr) health_->setPeriodNs(config_.period_ns);
}

std::int64_t FixedRateScheduler::gridAtOrAfter(std::int64_t t_ns) const noexcept {
  // k = ceil((t - phase) / period)
  const std::int64_t k = -floorDiv(-(t_ns - config_.phase_ns), config_.period_ns);
  return config_.phase_ns + k * config_.period_ns;
}

std::optional<Tick> FixedRateScheduler::waitNextTick(const std::atomic<bool>* stop) {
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
    overruns_ += pending_skipped_;
    if (health_ != nullptr) health_->addOverruns(pending_skipped_);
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

void FixedRateScheduler::finishTick() {
  const std::int64_t now = clock_.nowNs();
  if (health_ != nullptr) health_->recordTick(now - current_woke_ns_);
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
