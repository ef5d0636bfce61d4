#include "divnav/io/pose_consistency.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "divnav/core/rigid_pose.hpp"

namespace divnav::io {
namespace {

Status checkFrame(const RgbdFrameData& f, const char* name) {
  if (Status s = f.intrinsics.validate(); !s)
    return {s.code(), std::string(name) + ": " + s.message()};
  if (Status s = validateRigidTransform(f.T_W_C); !s) {
    return {s.code(), std::string(name) + ": " + s.message()};
  }
  const std::size_t n =
      static_cast<std::size_t>(f.width_px) * static_cast<std::size_t>(f.height_px);
  if (f.width_px != f.intrinsics.width_px || f.height_px != f.intrinsics.height_px ||
      f.depth_m.size() != n) {
    return {ErrorCode::kSizeMismatch,
            std::string(name) + ": depth is " + std::to_string(f.width_px) + "x" +
                std::to_string(f.height_px) + " with " + std::to_string(f.depth_m.size()) +
                " values, intrinsics " + std::to_string(f.intrinsics.width_px) + "x" +
                std::to_string(f.intrinsics.height_px)};
  }
  return Status::ok();
}

}  // namespace

Expected<PoseConsistency> checkPoseConsistency(const RgbdFrameData& a, const RgbdFrameData& b,
                                               const PoseConsistencyConfig& config) {
  if (config.pixel_stride < 1 || config.min_depth_m < 0.0 ||
      config.max_depth_m <= config.min_depth_m || !(config.max_residual_m > 0.0)) {
    return Status{ErrorCode::kInvalidArgument,
                  "PoseConsistencyConfig: need stride >= 1, 0 <= min_depth < max_depth, "
                  "max_residual > 0"};
  }
  if (Status s = checkFrame(a, "frame A"); !s) return s;
  if (Status s = checkFrame(b, "frame B"); !s) return s;

  // T_B_A = inverse(T_W_B) * T_W_A, with the rigid inverse (R^T, -R^T t).
  const Eigen::Matrix3d R_W_B = b.T_W_C.topLeftCorner<3, 3>();
  const Eigen::Vector3d t_W_B = b.T_W_C.block<3, 1>(0, 3);
  const Eigen::Matrix3d R = R_W_B.transpose() * a.T_W_C.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = R_W_B.transpose() * (a.T_W_C.block<3, 1>(0, 3) - t_W_B);
  const CameraIntrinsics& ka = a.intrinsics;
  const CameraIntrinsics& kb = b.intrinsics;
  auto valid = [&](double z) {
    return std::isfinite(z) && z >= config.min_depth_m && z <= config.max_depth_m;
  };

  PoseConsistency out;
  std::vector<double> residuals;
  for (int v = 0; v < a.height_px; v += config.pixel_stride) {
    for (int u = 0; u < a.width_px; u += config.pixel_stride) {
      const double z = a.depth_m[static_cast<std::size_t>(v) * a.width_px + u];
      if (!valid(z)) continue;
      ++out.points_tested;
      const Eigen::Vector3d p_A((u - ka.cx_px) * z / ka.fx_px, (v - ka.cy_px) * z / ka.fy_px, z);
      const Eigen::Vector3d p_B = R * p_A + t;
      if (p_B.z() <= 0.0) continue;
      const long ub = std::lround(kb.fx_px * p_B.x() / p_B.z() + kb.cx_px);
      const long vb = std::lround(kb.fy_px * p_B.y() / p_B.z() + kb.cy_px);
      if (ub < 0 || vb < 0 || ub >= b.width_px || vb >= b.height_px) continue;
      const double z_obs = b.depth_m[static_cast<std::size_t>(vb) * b.width_px + ub];
      if (!valid(z_obs)) continue;
      ++out.overlap;
      const double r = std::abs(p_B.z() - z_obs);
      if (r > config.max_residual_m) {
        ++out.occluded;
        continue;
      }
      residuals.push_back(r);
    }
  }
  if (residuals.empty()) {
    return Status{ErrorCode::kInvalidArgument,
                  "the two frames do not overlap (no point of A lands on a valid reading of B "
                  "within max_residual_m): check the poses and their convention (T_W_C)"};
  }
  const auto mid = residuals.begin() + static_cast<std::ptrdiff_t>(residuals.size() / 2);
  std::nth_element(residuals.begin(), mid, residuals.end());
  out.median_abs_residual_m = *mid;
  return out;
}

}  // namespace divnav::io
