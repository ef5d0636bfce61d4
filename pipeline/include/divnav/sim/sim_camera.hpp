#pragma once
/// @file sim_camera.hpp
/// SIMULATION ONLY. The simulated RGB-D camera's configuration (defaults: the paper's MultiON
/// setup, 256x256 pixels, 79 deg horizontal FOV).

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/status.hpp"

namespace divnav::sim {

struct SimCameraConfig {
  int width_px = 256;
  int height_px = 256;
  double hfov_deg = 79.0;
  double max_depth_m = 10.0;  ///< Beyond this the depth pixel is +inf (no return).

  CameraIntrinsics intrinsics() const {
    return CameraIntrinsics::fromHorizontalFov(width_px, height_px, hfov_deg);
  }
  /// ok, or which value is out of range (sizes 8..4096 px, 10..170 deg, depth > 0).
  Status validate() const;
};

}  // namespace divnav::sim
