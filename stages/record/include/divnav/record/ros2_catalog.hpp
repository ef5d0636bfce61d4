#pragma once
/// @file ros2_catalog.hpp
/// The ROS 2 types the recorder and replayer know (idl/ros2, docs/ros2.md): the ROS 2 type name
/// (sensor_msgs/msg/Image), its DDS descriptor, and its `ros2msg` schema text as MCAP stores it
/// (idl/ros2/ros2msg_definitions.json, made from the Jazzy definitions).

#include <dds/dds.h>

#include <string>
#include <vector>

namespace divnav::record {

struct Ros2Type {
  std::string name;  ///< sensor_msgs/msg/Image
  const dds_topic_descriptor_t* descriptor = nullptr;
  std::string ros2msg;  ///< the schema text (the definition and its dependencies)
};

/// Every known type; a lookup by name returns nullptr for an unknown one.
const std::vector<Ros2Type>& ros2Types();
const Ros2Type* findRos2Type(const std::string& name);

/// "sensor_msgs/Image" and "sensor_msgs/msg/Image" name the same type: the /msg/ form.
std::string canonicalRos2TypeName(const std::string& name);

}  // namespace divnav::record
