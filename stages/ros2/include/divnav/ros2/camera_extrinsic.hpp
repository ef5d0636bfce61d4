#pragma once
/// @file camera_extrinsic.hpp
/// The base -> camera optical frame (x right, y down, z forward) of the ROS 2 stages' configs:
/// keys camera_x_m, camera_y_m, camera_z_m (default 0) and camera_qx, camera_qy, camera_qz,
/// camera_qw (default the identity), read the same by ros2_ingest and ros2_out.

#include <Eigen/Core>

#include "divnav/core/status.hpp"
#include "divnav/graph/stage_registry.hpp"

namespace divnav::ros2 {

/// T_B_C from the keys above. kInvalidArgument naming them for a non-finite position or a
/// quaternion that is not unit length (within 1e-3).
Expected<Eigen::Matrix4d> parseCameraExtrinsic(graph::ConfigFields& f);

}  // namespace divnav::ros2
