// SIMULATION ONLY: simulated camera configuration.
#include "divnav/sim/sim_camera.hpp"

#include <cmath>

namespace divnav::sim {

Status SimCameraConfig::validate() const {
  if (width_px < 8 || height_px < 8 || width_px > 4096 || height_px > 4096) {
    return {ErrorCode::kInvalidArgument, "simulated camera size must be 8..4096 px per side (got " +
                                             std::to_string(width_px) + "x" +
                                             std::to_string(height_px) + ")"};
  }
  if (!std::isfinite(hfov_deg) || hfov_deg < 10.0 || hfov_deg > 170.0) {
    return {ErrorCode::kInvalidArgument, "simulated camera hfov_deg must be in [10, 170]"};
  }
  if (!std::isfinite(max_depth_m) || max_depth_m <= 0.0) {
    return {ErrorCode::kInvalidArgument, "simulated camera max_depth_m must be finite and > 0"};
  }
  return Status::ok();
}

}  // namespace divnav::sim
