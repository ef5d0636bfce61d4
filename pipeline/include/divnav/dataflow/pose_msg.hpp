#pragma once
/// @file pose_msg.hpp
/// The camera's pose at a frame (sim / robot -> select): what a stage needs that steers by the
/// robot's position without the images. Published with every observation, the same header.

#include <Eigen/Core>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

struct PoseMsg {
  MsgHeader header;  ///< The observation's header (source_seq: its frame).
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();

  /// A finite rigid transform (validateRigidTransform).
  Status validate() const;
};

}  // namespace divnav::dataflow
