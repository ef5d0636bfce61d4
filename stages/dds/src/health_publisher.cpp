#include "divnav/dds/health_publisher.hpp"

#include "divnav/dds/qos.hpp"
#include "divnav/runtime/host_clock.hpp"

#include <cstdio>

namespace divnav::dds {

void toHealthMessage(const runtime::StageHealthSnapshot& health, const char* stage,
                     divnav_msg_StageState state, std::int64_t stamp_ns,
                     divnav_msg_StageHealth& out) noexcept {
  std::snprintf(out.stage, sizeof(out.stage), "%s", stage == nullptr ? "" : stage);
  out.state = state;
  out.stamp_ns = stamp_ns;
  out.ticks = health.ticks;
  out.period_ns = health.period_ns;
  out.last_processing_ns = health.last_processing_ns;
  out.max_processing_ns = health.max_processing_ns;
  out.overruns = health.overruns;
  out.dropped = health.dropped;
  out.rejected = health.rejected;
  out.last_source_seq = health.last_source_seq;
  out.skipped = health.skipped;
  out.lost = health.lost;
  out.stale = health.stale;
  out.deadline_missed = health.deadline_missed;
  out.tick_p50_ns = health.tick_p50_ns;
  out.tick_p99_ns = health.tick_p99_ns;
  out.age_count = health.age_count;
  out.age_p50_ns = health.age_p50_ns;
  out.age_p99_ns = health.age_p99_ns;
}

Expected<HealthPublisher> HealthPublisher::create(const Participant& participant,
                                                  const std::string& stage,
                                                  const runtime::Clock& clock,
                                                  const HealthIdentity& identity) {
  if (stage.empty() || stage.size() > divnav_msg_kMaxNameLength ||
      identity.process.size() > divnav_msg_kMaxNameLength ||
      identity.host.size() > divnav_msg_kMaxNameLength ||
      identity.version.size() > divnav_msg_kMaxNameLength) {
    return Status(ErrorCode::kInvalidArgument,
                  "stage name '" + stage +
                      "' / process, host or version name: stage 1.., the "
                      "others 0.." +
                      std::to_string(divnav_msg_kMaxNameLength) + " characters");
  }
  HealthPublisher out(stage, identity, clock);
  auto topic = Topic<divnav_msg_StageHealth>::create(participant, topic_names::kStageHealth);
  if (!topic) return topic.status();
  out.topic_ = std::move(*topic);
  const QosBuilder qos = healthQos();
  auto writer = Writer<divnav_msg_StageHealth>::create(participant, out.topic_, qos.get());
  if (!writer) return writer.status();
  out.writer_ = std::move(*writer);
  return out;
}

Status HealthPublisher::publish(const runtime::StageHealthSnapshot& health,
                                divnav_msg_StageState state) {
  toHealthMessage(health, stage_.c_str(), state, clock_->nowNs(), sample_);
  sample_.wall_stamp_ns = runtime::wallNowNs() + identity_.test_wall_offset_ns;
  std::snprintf(sample_.process, sizeof(sample_.process), "%s", identity_.process.c_str());
  std::snprintf(sample_.host, sizeof(sample_.host), "%s", identity_.host.c_str());
  std::snprintf(sample_.version, sizeof(sample_.version), "%s", identity_.version.c_str());
  sample_.config_digest = identity_.config_digest;
  return writer_.write(sample_);
}

}  // namespace divnav::dds
