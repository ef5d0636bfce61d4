#pragma once
/// @file sim_frame.hpp
/// SIMULATION ONLY. One rendered camera frame: depth, per-pixel instance ids, RGB, intrinsics and
/// the exact camera pose.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/core/rgb_image.hpp"
#include "divnav/perception/encoder_input.hpp"

namespace divnav::sim {

struct SimFrame {
  int width_px = 0;
  int height_px = 0;
  std::vector<float> depth_m;  ///< Along the optical axis; +inf beyond range, 0 dropout.
  std::vector<std::uint32_t> instance_id;  ///< 0 = nothing hit.
  std::vector<std::uint8_t> rgb;           ///< 3 bytes per pixel, R G B.
  CameraIntrinsics intrinsics;
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();
  std::uint64_t frame_index = 0;  ///< Counts renders of the renderer that made it.

  DepthImageView depthView() const { return {depth_m.data(), width_px, height_px}; }
  RgbImageView rgbView() const { return {rgb.data(), width_px, height_px}; }
  LabelImageView labelView() const { return {instance_id.data(), width_px, height_px}; }
  EncoderInput encoderInput() const { return {rgbView(), labelView()}; }
};

}  // namespace divnav::sim
