#pragma once
/// @file depth_image.hpp
/// Non-owning view of a depth image in metres.

#include <cstddef>

namespace divnav {

/// Row-major depth image, depth along the camera's optical axis in metres (not ray length).
/// Values: finite > 0 = a reading; 0, negative or NaN = no reading; +inf = no return (beyond
/// range).
struct DepthImageView {
  const float* depth_m = nullptr;  ///< width_px * height_px values, row-major.
  int width_px = 0;
  int height_px = 0;

  std::size_t pixelCount() const noexcept {
    return static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px);
  }
  float at(int u, int v) const noexcept {
    return depth_m[static_cast<std::size_t>(v) * width_px + u];
  }
};

}  // namespace divnav
