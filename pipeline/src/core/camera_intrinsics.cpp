#include "divnav/core/camera_intrinsics.hpp"

#include <cmath>
#include <string>

namespace divnav {

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width_px, int height_px, double hfov_deg) {
  CameraIntrinsics k;
  k.width_px = width_px;
  k.height_px = height_px;
  const double half_fov_rad = 0.5 * hfov_deg * M_PI / 180.0;
  k.fx_px = 0.5 * width_px / std::tan(half_fov_rad);
  k.fy_px = k.fx_px;
  k.cx_px = 0.5 * (width_px - 1);
  k.cy_px = 0.5 * (height_px - 1);
  return k;
}

Status CameraIntrinsics::validate() const {
  if (!std::isfinite(fx_px) || !std::isfinite(fy_px) || !std::isfinite(cx_px) ||
      !std::isfinite(cy_px)) {
    return {ErrorCode::kNonFinite, "camera intrinsics contain NaN or infinity"};
  }
  if (fx_px <= 0.0 || fy_px <= 0.0) {
    return {ErrorCode::kInvalidArgument,
            "focal lengths must be positive (fx=" + std::to_string(fx_px) +
                ", fy=" + std::to_string(fy_px) + ")"};
  }
  if (width_px <= 0 || height_px <= 0) {
    return {ErrorCode::kInvalidArgument, "intrinsics image size must be positive (" +
                                             std::to_string(width_px) + "x" +
                                             std::to_string(height_px) + ")"};
  }
  if (cx_px < 0.0 || cx_px > width_px || cy_px < 0.0 || cy_px > height_px) {
    return {ErrorCode::kInvalidArgument,
            "principal point (" + std::to_string(cx_px) + ", " + std::to_string(cy_px) +
                ") outside the " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                " image (intrinsics of another camera or resolution?)"};
  }
  return Status::ok();
}

}  // namespace divnav
