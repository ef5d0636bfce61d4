#pragma once
/// @file lockstep_executor.hpp
/// Deterministic, faster-than-real-time execution of co-located stages: one simulated clock, and
/// at each tick every stage's tick() in a fixed order (the phase order of the graph), on the
/// calling thread. Evaluation and tests use it; the same stage objects run on StageThreads in
/// real time.

#include <cstdint>
#include <vector>

#include "divnav/dataflow/stage.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::dataflow {

class LockstepExecutor {
 public:
  /// Ticks every `period_ns` of simulated time, starting at clock.nowNs().
  LockstepExecutor(runtime::SimulatedClock& clock, std::int64_t period_ns);

  /// Adds a stage; stages tick in the order they were added.
  void add(Stage& stage) { stages_.push_back(&stage); }
  /// start() on every stage, in order. Stops at the first failure.
  Status start();
  /// One tick of every stage, then the clock advances by one period.
  void step();
  /// stop() on every stage (reverse order).
  void stop();

  std::uint64_t ticks() const noexcept { return tick_; }
  std::int64_t periodNs() const noexcept { return period_ns_; }

 private:
  runtime::SimulatedClock& clock_;
  std::int64_t period_ns_;
  std::uint64_t tick_ = 0;
  std::vector<Stage*> stages_;
};

}  // namespace divnav::dataflow
