#include "divnav/integrators/projection.hpp"

#include <gtest/gtest.h>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

TEST(Projection, BilinearTapsLikePyTorchAlignCornersFalse) {
  // src = max(0, (i + 0.5) * 24 / 640 - 0.5)
  BilinearTap t = bilinearTap(0, 640, 24);  // src = -0.48 -> clamped to 0
  EXPECT_EQ(t.i0, 0);
  EXPECT_EQ(t.i1, 1);
  EXPECT_FLOAT_EQ(t.w1, 0.0f);
  t = bilinearTap(320, 640, 24);  // src = 11.51875
  EXPECT_EQ(t.i0, 11);
  EXPECT_EQ(t.i1, 12);
  EXPECT_NEAR(t.w1, 0.51875f, 1e-6);
  t = bilinearTap(639, 640, 24);  // src = 23.48125: last patch, no right neighbour
  EXPECT_EQ(t.i0, 23);
  EXPECT_EQ(t.i1, 23);
  EXPECT_FLOAT_EQ(t.w1, 0.0f);
  t = bilinearTap(5, 10, 10);  // same resolution: exact patch, weight 0
  EXPECT_EQ(t.i0, 5);
  EXPECT_FLOAT_EQ(t.w1, 0.0f);
}

TEST(Projection, BackProjectionAndObstacleBandByHand) {
  // Level camera 1.0 m up at the origin looking along +x; pixel (u, v) with fx = fy = 100, cx = 50,
  // cy = 40, depth 2 m: p_C = ((u - 50) 2 / 100, (v - 40) 2 / 100, 2) -> p_W = (2, -x_C, 1 - y_C).
  CameraIntrinsics k{100, 100, 50, 40, 100, 80};
  const Eigen::Matrix4d T = testing::levelCameraPose(0, 0, 1.0, 0.0);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.block<3, 1>(0, 3);
  IntegrationConfig c;
  ProjectedPixel p = projectPixel(70, 40, 2.0f, k, R, t, c);
  EXPECT_NEAR(p.p_W.x(), 2.0, 1e-12);
  EXPECT_NEAR(p.p_W.y(), -0.4, 1e-12);
  EXPECT_NEAR(p.p_W.z(), 1.0, 1e-12);
  EXPECT_TRUE(p.obstacle);                     // 1.0 m is inside (0.28, 1.38)
  p = projectPixel(50, 75, 2.0f, k, R, t, c);  // z = 1 - 0.7 = 0.3
  EXPECT_TRUE(p.obstacle);
  p = projectPixel(50, 80, 2.0f, k, R, t, c);  // z = 0.2: floor clutter, not an obstacle
  EXPECT_FALSE(p.obstacle);
  p = projectPixel(50, 0, 2.0f, k, R, t, c);  // z = 1.8: above the band
  EXPECT_FALSE(p.obstacle);
  // z = 1 - (140 - 40) 2 / 100 = -1 (a stair down): the ray crosses z = 0 at lambda = 1 / 2.
  CameraIntrinsics tall{100, 100, 50, 40, 100, 200};
  p = projectPixel(50, 140, 2.0f, tall, R, t, c);
  EXPECT_TRUE(p.hole);
  EXPECT_TRUE(p.obstacle);
  EXPECT_NEAR(p.p_W.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.p_W.z(), 0.0, 1e-12);
}

// Issue 10, defect 6b: the simulation preset marks a hole 0.22 m below the floor, as OneMap's sim
// config (floor_threshold -1.1 m from a camera 0.88 m up); the Spot preset keeps 0.1 m.
TEST(Projection, HoleThresholdOfThePresets) {
  EXPECT_DOUBLE_EQ(IntegrationConfig::simulation().hole_depth_m, 0.22);
  EXPECT_DOUBLE_EQ(IntegrationConfig::oneMapReleased().hole_depth_m, 0.22);
  EXPECT_DOUBLE_EQ(IntegrationConfig::realRobot().hole_depth_m, 0.1);
  // Camera 0.88 m up, level, looking along +x; fy = 100, cy = 40, depth 2 m: z = 0.88 - (v - 40)
  // / 50.
  CameraIntrinsics k{100, 100, 50, 40, 100, 200};
  const Eigen::Matrix4d T = testing::levelCameraPose(0, 0, 0.88, 0.0);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.block<3, 1>(0, 3);
  const IntegrationConfig sim = IntegrationConfig::simulation();
  ProjectedPixel p = projectPixel(50, 97, 2.0f, k, R, t, sim);  // z = -0.26: a drop, a hole
  EXPECT_TRUE(p.hole);
  p = projectPixel(50, 90, 2.0f, k, R, t, sim);  // z = -0.12: below the old 0.1 m, not a hole
  EXPECT_FALSE(p.hole);
  EXPECT_FALSE(p.obstacle);
  EXPECT_TRUE(projectPixel(50, 90, 2.0f, k, R, t, IntegrationConfig::realRobot()).hole);
}

TEST(Projection, BlurHelpers) {
  EXPECT_EQ(blurHalfWidthCells(0.05, 0.1), 0);  // round-half-even, as Python: OneMap's blur off
  EXPECT_EQ(blurHalfWidthCells(0.25, 0.1), 2);  // 2.5 -> 2 (half to even)
  EXPECT_EQ(blurHalfWidthCells(0.3, 0.1), 3);
  EXPECT_EQ(blurHalfWidthCells(0.2, 0.1), 2);
  EXPECT_DOUBLE_EQ(blurSigmaCells(3.0, 0.01, 0.1), 0.3);
  EXPECT_DOUBLE_EQ(blurSigmaCells(0.0, 0.01, 0.1), 1e-6);
}

}  // namespace
}  // namespace divnav
