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
#include <memory>
#include <string>
#include <string_view>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/msg_header.hpp"
#include "divnav/runtime/fixed_rate_scheduler.hpp"
#include "divnav/runtime/stage_health.hpp"
#include "divnav/runtime/tick_trace.hpp"
#include "divnav/runtime/wake_signal.hpp"

namespace divnav::dataflow {

struct TickContext {
  std::uint64_t index = 0;           ///< Tick number on the stage's grid.
  std::int64_t now_ns = 0;           ///< Clock time the tick started (injectable clock).
  std::uint64_t skipped_before = 0;  ///< Grid points skipped since the previous tick (timer).
  bool by_input = false;  ///< Release::kInput: released by input (false: an idle tick, or timer).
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

  /// Scheduling of this stage (period 625 ms by default; phase offset within the period, or
  /// released by the arrival of its inputs).
  const runtime::SchedulerConfig& schedule() const noexcept { return schedule_; }
  void setSchedule(const runtime::SchedulerConfig& s) noexcept { schedule_ = s; }

  /// Inputs older than this when the stage acts on them are counted as stale (health) and logged
  /// (rate limited). 0: two periods of the stage's schedule.
  void setMaxInputAgeNs(std::int64_t ns) noexcept { max_input_age_ns_ = ns; }
  std::int64_t maxInputAgeNs() const noexcept {
    return max_input_age_ns_ > 0 ? max_input_age_ns_ : 2 * schedule_.period_ns;
  }

  /// Released by input: how long the stage holds an input that waits for something it depends
  /// on (the query in force for the frame, the frame's other products, a verdict) before it goes
  /// on without it (counted stale, logged). 0: four periods of the stage's schedule.
  void setMaxWaitNs(std::int64_t ns) noexcept { max_wait_ns_ = ns; }
  std::int64_t maxWaitNs() const noexcept {
    return max_wait_ns_ > 0 ? max_wait_ns_ : 4 * schedule_.period_ns;
  }
  /// TEST ONLY (stage key test_delay_ms): the wall-clock runner (StageThread) sleeps this long
  /// before every tick, inside the tick's measured time (so its outputs come that much later), so
  /// a benchmark harness can be checked against a known delay. Lockstep ignores it. 0: none.
  void setTestDelayNs(std::int64_t ns) noexcept { test_delay_ns_ = ns; }
  std::int64_t testDelayNs() const noexcept { return test_delay_ns_; }
  /// Benchmarks only: keep per-frame tick times (runtime/tick_trace.hpp) when the stage runs on
  /// a StageThread. Set up before the thread starts; read tickTrace() after it stopped.
  void enableTickTrace() { tick_trace_ = std::make_unique<runtime::TickTrace>(); }
  runtime::TickTrace* tickTrace() noexcept { return tick_trace_.get(); }
  const runtime::TickTrace* tickTrace() const noexcept { return tick_trace_.get(); }
  /// Whether the stage is released by its inputs (and so may wait for them).
  bool releasedByInput() const noexcept { return schedule_.release == runtime::Release::kInput; }

  runtime::StageHealth& health() noexcept { return health_; }
  const runtime::StageHealth& health() const noexcept { return health_; }
  /// The signal this stage's input mailboxes notify (wired by the process host around
  /// connect(); Bus::setSubscriberWake). Release::kInput waits on it.
  runtime::WakeSignal& wake() noexcept { return wake_; }

 protected:
  /// Counts a rejected input and logs why (rate limited: the first 5, then every 100th).
  void reject(const std::string& what, const Status& why);
  /// Counts inputs lost before this stage took them (a full queue, an exhausted pool) and logs
  /// (rate limited like reject()).
  void lost(std::string_view what, std::uint64_t count);
  /// Counts (as lost) an input this stage took and accepted but can never use, and logs why
  /// (rate limited like reject()): the half of a frame whose partner never came.
  void gaveUp(std::string_view what, std::string_view why);
  /// Records the age of an input the stage acts on: now_ns (the tick's clock time) minus the
  /// source frame's stamp; for a frame from another host (header.source_host), CLOCK_REALTIME
  /// now minus its shared-clock stamp (runtime/host_clock.hpp). Returns false (counted as stale,
  /// logged rate-limited) if it is older than maxInputAgeNs(). Inputs without a stamp (0) are
  /// not recorded.
  bool noteInputAge(const MsgHeader& input, std::int64_t now_ns, std::string_view what);

 private:
  std::string name_;
  runtime::SchedulerConfig schedule_;
  runtime::StageHealth health_;
  runtime::WakeSignal wake_;
  std::int64_t max_input_age_ns_ = 0;
  std::int64_t max_wait_ns_ = 0;
  std::int64_t test_delay_ns_ = 0;
  std::unique_ptr<runtime::TickTrace> tick_trace_;
  std::uint64_t rejected_logged_ = 0;
  std::uint64_t lost_logged_ = 0;
  std::uint64_t stale_logged_ = 0;
};

/// connect() with the stage's wake signal and health attached to every subscription it makes
/// (what process hosts and executors call instead of stage.connect(bus)).
Status connectStage(Stage& stage, Bus& bus);

}  // namespace divnav::dataflow
