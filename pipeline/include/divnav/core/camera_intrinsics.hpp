#pragma once
/// @file camera_intrinsics.hpp
/// Pinhole intrinsics of a depth camera (no distortion: depth images are expected rectified).

#include "divnav/core/status.hpp"

namespace divnav {

/// Pinhole model, pixel coordinates with (0,0) at the centre of the top-left pixel,
/// u to the right, v down (OpenCV). Camera frame C: x right, y down, z forward.
struct CameraIntrinsics {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  int width_px = 0;
  int height_px = 0;

  /// Intrinsics for a square-pixel camera with the principal point at the image centre and a
  /// horizontal field of view of hfov_deg (the simulator's camera).
  static CameraIntrinsics fromHorizontalFov(int width_px, int height_px, double hfov_deg);

  /// ok, or why these intrinsics cannot be used (non-finite, non-positive focal length or size).
  Status validate() const;
};

}  // namespace divnav
