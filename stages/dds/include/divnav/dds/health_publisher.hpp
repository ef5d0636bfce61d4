#pragma once
/// @file health_publisher.hpp
/// Publishes a stage's StageHealth (keyed by stage name, TRANSIENT_LOCAL) from its runtime
/// counters.

#include <string>

#include "DivNav.h"
#include "divnav/core/status.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/topic.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/stage_health.hpp"

namespace divnav::dds {

/// Fills a StageHealth sample from the runtime counters. `stage` is truncated to the IDL bound.
void toHealthMessage(const runtime::StageHealthSnapshot& health, const char* stage,
                     divnav_msg_StageState state, std::int64_t stamp_ns,
                     divnav_msg_StageHealth& out) noexcept;

/// Who publishes: filled into every sample.
struct HealthIdentity {
  std::string process;
  std::string host;
  std::string version;
  std::uint64_t config_digest = 0;
  /// TEST ONLY: added to the published wall stamp (a host whose clock is off, for the skew test).
  std::int64_t test_wall_offset_ns = 0;
};

/// One per stage. publish() is called from the stage's worker once per tick; NOT thread safe.
/// The sample is a member: no allocation per publish (StageHealth has no sequences).
class HealthPublisher {
 public:
  /// Creates topic_names::kStageHealth with healthQos(). `stage` and `process` must fit the IDL
  /// bound (64 chars).
  static Expected<HealthPublisher> create(const Participant& participant, const std::string& stage,
                                          const runtime::Clock& clock,
                                          const HealthIdentity& identity = {});

  /// Writes the current counters with `state`; the stamp is the clock's now.
  Status publish(const runtime::StageHealthSnapshot& health, divnav_msg_StageState state);

  const Writer<divnav_msg_StageHealth>& writer() const noexcept { return writer_; }

 private:
  HealthPublisher(std::string stage, HealthIdentity identity, const runtime::Clock& clock)
      : stage_(std::move(stage)), identity_(std::move(identity)), clock_(&clock) {}
  std::string stage_;
  HealthIdentity identity_;
  const runtime::Clock* clock_;
  Topic<divnav_msg_StageHealth> topic_;
  Writer<divnav_msg_StageHealth> writer_;
  divnav_msg_StageHealth sample_{};
};

}  // namespace divnav::dds
