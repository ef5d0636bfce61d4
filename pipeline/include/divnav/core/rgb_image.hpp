#pragma once
/// @file rgb_image.hpp
/// Non-owning views of colour and label images.

#include <cstddef>
#include <cstdint>

namespace divnav {

/// Row-major 8-bit RGB image, 3 bytes per pixel in R, G, B order.
struct RgbImageView {
  const std::uint8_t* rgb = nullptr;
  int width_px = 0;
  int height_px = 0;

  std::size_t pixelCount() const noexcept {
    return static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px);
  }
};

/// Row-major per-pixel instance ids (simulation only: a real camera has none). 0 = no instance.
struct LabelImageView {
  const std::uint32_t* instance_id = nullptr;
  int width_px = 0;
  int height_px = 0;
};

}  // namespace divnav
