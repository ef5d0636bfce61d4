#pragma once
/// @file rigid_pose.hpp
/// Checks on 4x4 homogeneous transforms such as T_W_C (camera C to world W).

#include <Eigen/Core>

#include "divnav/core/status.hpp"

namespace divnav {

/// Tolerance on ||R^T R - I||_F for a rotation to count as orthonormal.
inline constexpr double kRotationOrthonormalTolerance = 1e-3;

/// ok if T is a finite rigid transform: last row (0,0,0,1), R^T R = I within
/// kRotationOrthonormalTolerance, det(R) > 0. Otherwise kNonFinite or kBadPose with the reason.
Status validateRigidTransform(const Eigen::Matrix4d& T);

/// Yaw (rotation about world z) of the camera's optical axis, radians, in (-pi, pi].
double opticalAxisYaw(const Eigen::Matrix4d& T_W_C);

/// T from translation (tx,ty,tz) and unit quaternion (qx,qy,qz,qw). The quaternion is
/// renormalised if |‖q‖² − 1| ≤ 1e-2 (tf2's tolerance), else kBadPose.
Expected<Eigen::Matrix4d> transformFromTranslationQuaternion(double tx, double ty, double tz,
                                                             double qx, double qy, double qz,
                                                             double qw);

}  // namespace divnav
