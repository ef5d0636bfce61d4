#include "divnav/dds/health_publisher.hpp"

#include "divnav/dds/conversions.hpp"
#include "divnav/dds/qos.hpp"

#include <cstdio>

namespace divnav::dds {

Expected<HealthPublisher> HealthPublisher::create(const Participant& participant,
                                                  const std::string& stage,
                                                  const runtime::Clock& clock,
                                                  const std::string& process) {
  if (stage.empty() || stage.size() > divnav_msg_kMaxNameLength ||
      process.size() > divnav_msg_kMaxNameLength) {
    return Status(ErrorCode::kInvalidArgument,
                  "stage name '" + stage + "' / process name '" + process + "': must be 1.." +
                      std::to_string(divnav_msg_kMaxNameLength) + " characters");
  }
  HealthPublisher out(stage, process, clock);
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
  std::snprintf(sample_.process, sizeof(sample_.process), "%s", process_.c_str());
  return writer_.write(sample_);
}

}  // namespace divnav::dds
