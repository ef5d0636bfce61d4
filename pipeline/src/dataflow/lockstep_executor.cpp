#include "divnav/dataflow/lockstep_executor.hpp"

namespace divnav::dataflow {

LockstepExecutor::LockstepExecutor(runtime::SimulatedClock& clock, std::int64_t period_ns)
    : clock_(clock), period_ns_(period_ns) {}

Status LockstepExecutor::start() {
  for (Stage* s : stages_) {
    s->health().setPeriodNs(period_ns_);
    if (Status st = s->start(); !st) {
      return Status(st.code(), "stage '" + s->name() + "' failed to start: " + st.message());
    }
  }
  return Status::ok();
}

void LockstepExecutor::step() {
  const TickContext ctx{tick_, clock_.nowNs(), 0};
  for (Stage* s : stages_) {
    const std::int64_t t0 = monotonicNowNs();
    s->tick(ctx);
    s->health().recordTick(monotonicNowNs() - t0);
  }
  ++tick_;
  clock_.advanceNs(period_ns_);
}

void LockstepExecutor::stop() {
  for (auto it = stages_.rbegin(); it != stages_.rend(); ++it) (*it)->stop();
}

}  // namespace divnav::dataflow
