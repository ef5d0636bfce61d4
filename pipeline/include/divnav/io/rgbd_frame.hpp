#pragma once
/// @file rgbd_frame.hpp
/// One decoded frame of a recorded RGB-D sequence: depth in metres, RGB, intrinsics and pose.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/core/rgb_image.hpp"

namespace divnav::io {

/// A frame as the map wants it, independent of the file format it came from.
/// Camera frame C: x right, y down, z forward (OpenCV). T_W_C maps points in C to the dataset's
/// world frame W (which need not be z-up: see gravity_alignment.hpp).
struct RgbdFrameData {
  std::size_t index = 0;  ///< Position in the sequence, 0-based.
  int file_number = 0;  ///< The number in the file names (slambook2 counts from 1, open3d from 0).
  int width_px = 0;
  int height_px = 0;
  /// width_px * height_px depths along the optical axis in metres, row-major; 0 = no reading.
  std::vector<float> depth_m;
  /// width_px * height_px * 3 bytes, row-major, R, G, B order.
  std::vector<std::uint8_t> rgb;
  CameraIntrinsics intrinsics;
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();

  /// Views into depth_m / rgb; valid while this object lives and its vectors are not resized.
  DepthImageView depthView() const noexcept { return {depth_m.data(), width_px, height_px}; }
  RgbImageView rgbView() const noexcept { return {rgb.data(), width_px, height_px}; }
};

}  // namespace divnav::io
