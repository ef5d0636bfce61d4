#include "divnav/core/rigid_pose.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace divnav {
namespace {

TEST(RigidPose, AcceptsRotationAndTranslation) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  T.block<3, 1>(0, 3) = Eigen::Vector3d(1, -2, 3);
  EXPECT_TRUE(validateRigidTransform(T).isOk());
}

TEST(RigidPose, RejectsNaN) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validateRigidTransform(T).code(), ErrorCode::kNonFinite);
}

TEST(RigidPose, RejectsScaledRotation) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() *= 1.01;
  EXPECT_EQ(validateRigidTransform(T).code(), ErrorCode::kBadPose);
}

TEST(RigidPose, RejectsReflection) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 0) = -1.0;
  EXPECT_EQ(validateRigidTransform(T).code(), ErrorCode::kBadPose);
}

TEST(RigidPose, RejectsBadLastRow) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(3, 0) = 0.5;
  EXPECT_EQ(validateRigidTransform(T).code(), ErrorCode::kBadPose);
}

TEST(RigidPose, OpticalAxisYaw) {
  // Camera looking along world +y: camera z axis = world y.
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  EXPECT_NEAR(opticalAxisYaw(T), M_PI / 2, 1e-12);
}

TEST(RigidPose, QuaternionRenormalisedWithinTolerance) {
  auto T = transformFromTranslationQuaternion(1, 2, 3, 0, 0, 0, 1.004);
  ASSERT_TRUE(T.hasValue());
  EXPECT_TRUE(validateRigidTransform(*T).isOk());
  EXPECT_DOUBLE_EQ((*T)(2, 3), 3.0);
  auto bad = transformFromTranslationQuaternion(0, 0, 0, 0, 0, 0, 1.2);
  EXPECT_FALSE(bad.hasValue());
  EXPECT_EQ(bad.status().code(), ErrorCode::kBadPose);
}

}  // namespace
}  // namespace divnav
