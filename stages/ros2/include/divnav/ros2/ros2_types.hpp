#pragma once
/// @file ros2_types.hpp
/// The ROS 2 wire types (idl/ros2, docs/ros2.md) registered with TopicTraits, and stamps.

#include <cstdint>

#include "builtin_interfaces.h"
#include "divnav/dds/topic.hpp"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"
#include "std_msgs.h"
#include "tf2_msgs.h"
#include "visualization_msgs.h"

DIVNAV_DDS_TOPIC_TYPE(sensor_msgs_msg_dds__Image_);
DIVNAV_DDS_TOPIC_TYPE(sensor_msgs_msg_dds__CameraInfo_);
DIVNAV_DDS_TOPIC_TYPE(nav_msgs_msg_dds__Odometry_);
DIVNAV_DDS_TOPIC_TYPE(tf2_msgs_msg_dds__TFMessage_);
DIVNAV_DDS_TOPIC_TYPE(nav_msgs_msg_dds__OccupancyGrid_);
DIVNAV_DDS_TOPIC_TYPE(nav_msgs_msg_dds__Path_);
DIVNAV_DDS_TOPIC_TYPE(geometry_msgs_msg_dds__Twist_);
DIVNAV_DDS_TOPIC_TYPE(visualization_msgs_msg_dds__MarkerArray_);
DIVNAV_DDS_TOPIC_TYPE(std_msgs_msg_dds__String_);

namespace divnav::ros2 {

/// builtin_interfaces/Time in nanoseconds (negative seconds allowed, as ROS 2 allows them).
inline std::int64_t stampNs(const builtin_interfaces_msg_dds__Time_& t) noexcept {
  return static_cast<std::int64_t>(t.sec) * 1'000'000'000 + static_cast<std::int64_t>(t.nanosec);
}

/// Nanoseconds as builtin_interfaces/Time (nanosec in [0, 1e9), sec rounded down).
inline builtin_interfaces_msg_dds__Time_ rosTime(std::int64_t ns) noexcept {
  std::int64_t sec = ns / 1'000'000'000, rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --sec;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
}

/// The DDS topic of a ROS 2 topic name: "rt" + the name with a leading '/' ("/odom" -> "rt/odom").
inline std::string ddsTopicOf(const std::string& ros_topic) {
  return "rt" + (ros_topic.empty() || ros_topic[0] != '/' ? "/" + ros_topic : ros_topic);
}

}  // namespace divnav::ros2
