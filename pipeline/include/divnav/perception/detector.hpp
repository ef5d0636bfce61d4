#pragma once
/// @file detector.hpp
/// Interface of an object detector (YOLOv7 / YOLO-World on a real robot; simulated in simulation).

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/perception/encoder_input.hpp"

namespace divnav {

/// Axis-aligned box in pixel coordinates, [x_min, x_max) x [y_min, y_max).
struct PixelBox {
  int x_min_px = 0;
  int y_min_px = 0;
  int x_max_px = 0;
  int y_max_px = 0;
};

struct Detection {
  std::string label;   ///< The class text the detector was asked for.
  float score = 0.0f;  ///< Confidence in [0, 1].
  PixelBox box;
  std::uint32_t instance_id =
      0;  ///< Simulation only (ground truth the detector fired on); 0 if unknown.
};

class Detector {
 public:
  virtual ~Detector() = default;
  /// Detects instances of any of `classes` (open vocabulary) in the frame; appends to `out`
  /// after clearing it. NOT thread safe unless the implementation says so.
  virtual Status detect(const EncoderInput& input, const std::vector<std::string>& classes,
                        std::vector<Detection>& out) = 0;
  /// The camera position (world frame, m) of the next frame to detect in: a detector that
  /// scores by distance uses it; the default ignores it.
  virtual void setCameraPosition(double x_m, double y_m, double z_m) {
    (void)x_m;
    (void)y_m;
    (void)z_m;
  }
};

}  // namespace divnav
