#include "divnav/core/rigid_pose.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

namespace divnav {

Status validateRigidTransform(const Eigen::Matrix4d& T) {
  if (!T.allFinite()) return {ErrorCode::kNonFinite, "pose contains NaN or infinity"};
  const Eigen::RowVector4d last = T.row(3);
  if (last != Eigen::RowVector4d(0, 0, 0, 1)) {
    return {ErrorCode::kBadPose, "pose's last row must be (0 0 0 1)"};
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (err > kRotationOrthonormalTolerance) {
    return {ErrorCode::kBadPose,
            "pose rotation is not orthonormal (||R^T R - I|| = " + std::to_string(err) +
                ", tolerance " + std::to_string(kRotationOrthonormalTolerance) + ")"};
  }
  if (R.determinant() <= 0.0) {
    return {ErrorCode::kBadPose, "pose rotation is a reflection (det(R) <= 0)"};
  }
  return Status::ok();
}

double opticalAxisYaw(const Eigen::Matrix4d& T_W_C) {
  const Eigen::Vector3d z_W = T_W_C.block<3, 1>(0, 2);  // camera z axis in world
  return std::atan2(z_W.y(), z_W.x());
}

Expected<Eigen::Matrix4d> transformFromTranslationQuaternion(double tx, double ty, double tz,
                                                             double qx, double qy, double qz,
                                                             double qw) {
  Eigen::Quaterniond q(qw, qx, qy, qz);
  if (!q.coeffs().allFinite() || !std::isfinite(tx) || !std::isfinite(ty) || !std::isfinite(tz)) {
    return Status{ErrorCode::kNonFinite, "pose contains NaN or infinity"};
  }
  const double n2 = q.squaredNorm();
  if (std::abs(n2 - 1.0) > 1e-2) {
    return Status{ErrorCode::kBadPose,
                  "quaternion is not unit (|q|^2 = " + std::to_string(n2) + ")"};
  }
  q.normalize();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = q.toRotationMatrix();
  T.block<3, 1>(0, 3) = Eigen::Vector3d(tx, ty, tz);
  return T;
}

}  // namespace divnav
