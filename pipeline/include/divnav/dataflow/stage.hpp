#pragma once
/// @file stage.hpp
/// A stage of the dataflow graph: declares its topics on a Bus, then does one unit of work per
/// tick. The same stage object runs co-located with others (in-process topics, by pointer) or
/// alone in a process whose topics are bridged to DDS (stages/): stage code never sees DDS.
///
/// Threading: connect() and start() run on the set-up thread; tick() and stop() on the stage's
/// worker thread (or the lockstep executor's). Nothing in a stage is shared with another stage
/// except through topics.

#include <cstdint>
#include <string>
#include <string_view>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/runtime/fixed_rate_scheduler.hpp"
#include "divnav/runtime/stage_health.hpp"

namespace divnav::dataflow {

struct TickContext {
  std::uint64_t index = 0;           ///< Tick number on the stage's grid.
  std::int64_t now_ns = 0;           ///< Clock time the tick started (injectable clock).
  std::uint64_t skipped_before = 0;  ///< Ticks skipped (overruns) since the previous tick.
};

class Stage {
 public:
  explicit Stage(std::string name) : name_(std::move(name)) {}
  virtual ~Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;

  const std::string& name() const noexcept { return name_; }
  /// Declares publishers and subscriptions. Fails on a topic conflict.
  virtual Status connect(Bus& bus) = 0;
  /// After every stage of the process is connected, before the first tick (load checkpoints...).
  virtual Status start() { return Status::ok(); }
  /// One period's work. Must not throw or block; bad input is rejected and counted.
  virtual void tick(const TickContext& ctx) = 0;
  /// Graceful shutdown on the worker thread after the last tick (final checkpoint...).
  virtual void stop() {}

  /// Scheduling of this stage (period 625 ms by default; phase offset within the period).
  const runtime::SchedulerConfig& schedule() const noexcept { return schedule_; }
  void setSchedule(const runtime::SchedulerConfig& s) noexcept { schedule_ = s; }

  runtime::StageHealth& health() noexcept { return health_; }
  const runtime::StageHealth& health() const noexcept { return health_; }

 protected:
  /// Counts a rejected input and logs why (rate limited: the first 5, then every 100th).
  void reject(const std::string& what, const Status& why);
  /// Counts inputs lost before this stage took them (e.g. a full queue) and logs.
  void lost(std::string_view what, std::uint64_t count);

 private:
  std::string name_;
  runtime::SchedulerConfig schedule_;
  runtime::StageHealth health_;
  std::uint64_t rejected_logged_ = 0;
};

}  // namespace divnav::dataflow
