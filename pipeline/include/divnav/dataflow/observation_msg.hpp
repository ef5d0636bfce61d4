#pragma once
/// @file observation_msg.hpp
/// One posed RGB-D frame (idl Observation). header.source_seq / source_stamp_ns are the frame's
/// own.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/core/rgb_image.hpp"
#include "divnav/core/status.hpp"
#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

struct ObservationMsg {
  MsgHeader header;
  std::string frame_id = "camera";
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;  ///< width x height x 3, row-major (may be empty: depth only).
  std::vector<float> depth_m;     ///< width x height, row-major; 0 or NaN = no reading.
  /// Simulation only: per-pixel instance id (0 = none), width x height; empty on a real robot.
  std::vector<std::uint32_t> labels;
  CameraIntrinsics intrinsics;
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();

  DepthImageView depthView() const noexcept;
  RgbImageView rgbView() const noexcept;
  LabelImageView labelView() const noexcept;  ///< Null view when there are no labels.
  /// Sizes agree, intrinsics valid, T_W_C a finite rigid transform. Depth values themselves are
  /// judged per pixel by the integrator (NaN/negative pixels are skipped, not fatal).
  Status validate() const;
};

}  // namespace divnav::dataflow
