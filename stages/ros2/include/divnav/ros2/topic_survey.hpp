#pragma once
/// @file topic_survey.hpp
/// What a robot publishes, as DDS discovery sees it: every writer's topic and type (Cyclone's
/// DCPSPublication built-in topic), grouped by topic, with the ROS 2 name and whether divnav knows
/// the type (idl/ros2). `divnav ros2-topics` prints it, to check the wiring of ros2_ingest before
/// a run (docs/ros2.md).

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dds/participant.hpp"

namespace divnav::ros2 {

struct SurveyedTopic {
  std::string dds_topic;  ///< rt/camera/color/image_raw
  std::string ros_topic;  ///< /camera/color/image_raw ("" if not an rt/ topic)
  std::string dds_type;   ///< sensor_msgs::msg::dds_::Image_
  std::string ros_type;   ///< sensor_msgs/msg/Image ("" if not a ROS 2 type name)
  bool known = false;     ///< divnav has this type (idl/ros2)
  int writers = 0;
  bool reliable = false;  ///< at least one writer is reliable
  bool transient_local = false;
};

/// Listens for `seconds` and returns the topics seen, sorted by name (this participant's own
/// writers left out).
Expected<std::vector<SurveyedTopic>> surveyTopics(const dds::Participant& participant,
                                                  double seconds);

/// "sensor_msgs::msg::dds_::Image_" -> "sensor_msgs/msg/Image" ("" for any other name).
std::string rosTypeOf(const std::string& dds_type);

}  // namespace divnav::ros2
