#include "divnav/ros2/camera_extrinsic.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace divnav::ros2 {

Expected<Eigen::Matrix4d> parseCameraExtrinsic(graph::ConfigFields& f) {
  double x = 0, y = 0, z = 0, qx = 0, qy = 0, qz = 0, qw = 1;
  for (Status s : {f.get("camera_x_m", x), f.get("camera_y_m", y), f.get("camera_z_m", z),
                   f.get("camera_qx", qx), f.get("camera_qy", qy), f.get("camera_qz", qz),
                   f.get("camera_qw", qw)}) {
    if (!s) return s;
  }
  const double qn = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (!std::isfinite(qn) || std::abs(qn - 1.0) > 1e-3) {
    return Status(ErrorCode::kInvalidArgument,
                  f.where() + ": camera_qx..qw must be a unit quaternion");
  }
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    return Status(ErrorCode::kInvalidArgument, f.where() + ": camera_x_m..z_m must be finite");
  }
  Eigen::Matrix4d T_B_C = Eigen::Matrix4d::Identity();
  T_B_C.topLeftCorner<3, 3>() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  T_B_C(0, 3) = x;
  T_B_C(1, 3) = y;
  T_B_C(2, 3) = z;
  return T_B_C;
}

}  // namespace divnav::ros2
