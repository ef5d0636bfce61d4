#include "divnav/dds/health_publisher.hpp"

#include "divnav/dds/conversions.hpp"
#include "divnav/dds/qos.hpp"

namespace divnav::dds {

Expected<HealthPublisher> HealthPublisher::create(const Participant& participant,
                                                  const std::string& stage,
                                                  const runtime::Clock& clock) {
  if (stage.empty() || stage.size() > divnav_msg_kMaxNameLength) {
    return Status(ErrorCode::kInvalidArgument, "stage name '" + stage + "': must be 1.." +
                                                   std::to_string(divnav_msg_kMaxNameLength) +
                                                   " characters");
  }
  HealthPublisher out(stage, clock);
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
  return writer_.write(sample_);
}

}  // namespace divnav::dds
