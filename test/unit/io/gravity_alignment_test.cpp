#include "divnav/io/gravity_alignment.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "divnav/io/rgbd_sequence.hpp"
#include "io_test_support.hpp"

namespace divnav::io {
namespace {

using test_support::renderPlaneDepth;
using ::testing::HasSubstr;

CameraIntrinsics testIntrinsics() {
  CameraIntrinsics k;
  k.fx_px = k.fy_px = 250.0;  // wide (65 x 51 deg) so that level cameras see the floor
  k.cx_px = 159.5;
  k.cy_px = 119.5;
  k.width_px = 320;
  k.height_px = 240;
  return k;
}

/// Camera in a z-up frame M at `position`, looking along yaw (about +z), pitched down by
/// pitch_rad and rolled by roll_rad about its optical axis. Camera axes: x right, y down, z fwd.
Eigen::Matrix4d cameraInZUpFrame(const Eigen::Vector3d& position, double yaw_rad, double pitch_rad,
                                 double roll_rad = 0.0) {
  Eigen::Matrix3d level;  // columns: x_C, y_C, z_C in M for a level camera looking along +x
  level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix() * level *
                            Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitX()).matrix() *
                            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).matrix();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.block<3, 1>(0, 3) = position;
  return T;
}

/// A floor (z_M = 0) and a wall (x_M = 6) seen from cameras whose poses are given in a tilted,
/// shifted world frame W (T_W_M below), as a dataset whose world is not z-up would be.
struct SyntheticScene {
  Eigen::Matrix4d T_W_M = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Matrix4d> T_W_C;
  std::vector<std::vector<float>> depth;
  std::vector<PosedDepthView> views;

  void addCamera(const Eigen::Matrix4d& T_M_C) {
    const CameraIntrinsics k = testIntrinsics();
    const Eigen::Matrix4d T = T_W_M * T_M_C;
    const Eigen::Matrix3d R_W_M = T_W_M.topLeftCorner<3, 3>();
    const Eigen::Vector3d t_W_M = T_W_M.block<3, 1>(0, 3);
    const Eigen::Vector3d floor_n = R_W_M * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d wall_n = R_W_M * Eigen::Vector3d::UnitX();
    auto floor = renderPlaneDepth(k, T, floor_n, floor_n.dot(t_W_M));
    const auto wall = renderPlaneDepth(k, T, wall_n, wall_n.dot(t_W_M) + 6.0);
    for (std::size_t i = 0; i < floor.size(); ++i) {
      if (wall[i] > 0.0f && (floor[i] == 0.0f || wall[i] < floor[i])) floor[i] = wall[i];
    }
    T_W_C.push_back(T);
    depth.push_back(std::move(floor));
  }
  std::span<const PosedDepthView> finish() {
    views.clear();
    for (std::size_t i = 0; i < depth.size(); ++i) {
      views.push_back({{depth[i].data(), testIntrinsics().width_px, testIntrinsics().height_px},
                       testIntrinsics(),
                       T_W_C[i]});
    }
    return views;
  }
};

SyntheticScene makeScene(double pitch_rad) {
  SyntheticScene s;
  s.T_W_M.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1.0, 0.4).normalized()).matrix();
  s.T_W_M.block<3, 1>(0, 3) = Eigen::Vector3d(0.5, -2.0, 1.0);
  s.addCamera(cameraInZUpFrame({0.0, 0.0, 1.2}, 0.0, pitch_rad));
  s.addCamera(cameraInZUpFrame({0.5, 0.3, 1.2}, 0.3, pitch_rad));
  s.addCamera(cameraInZUpFrame({1.0, -0.2, 1.2}, -0.25, pitch_rad));
  return s;
}

TEST(GravityAlignment, RecoversFloorAndUpOfSyntheticScene) {
  const double pitch = 15.0 * M_PI / 180.0;
  SyntheticScene scene = makeScene(pitch);
  auto result = estimateGravityAlignment(scene.finish());
  ASSERT_TRUE(result) << result.status().toString();
  const Eigen::Vector3d true_up = scene.T_W_M.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(result->floor_from_plane);
  EXPECT_LT((result->up_W - true_up).norm(), 1e-5);
  // The pitched cameras bias the pose-only prior; the floor plane fixes it.
  EXPECT_GT(std::acos(result->prior_up_W.dot(true_up)), 5.0 * M_PI / 180.0);
  ASSERT_EQ(result->camera_height_m.size(), 3u);
  for (double h : result->camera_height_m) EXPECT_NEAR(h, 1.2, 1e-4);
  EXPECT_LT(result->floor_rms_m, 5e-3);  // includes the wall strip inside the 3 cm band
  EXPECT_LT(result->fraction_below_floor, 1e-9);
  EXPECT_NEAR(result->max_camera_tilt_deg, 15.0, 1e-3);
  // T_M_W is rigid and takes the true floor to z = 0 and true up to +z.
  const Eigen::Matrix3d R = result->T_M_W.topLeftCorner<3, 3>();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((R * true_up - Eigen::Vector3d::UnitZ()).norm(), 1e-5);
  for (const Eigen::Vector3d& p_M : {Eigen::Vector3d(1, 2, 0), Eigen::Vector3d(-3, 0.5, 0)}) {
    const Eigen::Vector3d p_W =
        scene.T_W_M.topLeftCorner<3, 3>() * p_M + scene.T_W_M.block<3, 1>(0, 3);
    const Eigen::Vector4d q = result->T_M_W * p_W.homogeneous();
    EXPECT_NEAR(q.z(), 0.0, 1e-4);
  }
}

TEST(GravityAlignment, PercentileFallbackWhenNoPlaneQualifies) {
  SyntheticScene scene = makeScene(0.0);
  GravityAlignmentConfig config;
  config.min_floor_inliers = 1u << 30;
  auto result = estimateGravityAlignment(scene.finish(), config);
  ASSERT_TRUE(result) << result.status().toString();
  EXPECT_FALSE(result->floor_from_plane);
  const Eigen::Vector3d true_up = scene.T_W_M.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((result->up_W - true_up).norm(), 1e-9);  // level cameras: the prior is exact
  for (double h : result->camera_height_m) EXPECT_NEAR(h, 1.2, 1e-4);
}

TEST(GravityAlignment, RejectsCamerasThatAreNotLevel) {
  SyntheticScene scene = makeScene(0.0);
  scene.addCamera(cameraInZUpFrame({0.0, 1.0, 1.2}, 0.0, 0.0, M_PI / 2));  // on its side
  auto result = estimateGravityAlignment(scene.finish());
  ASSERT_FALSE(result);
  EXPECT_EQ(result.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("camera 3"));
  EXPECT_THAT(result.status().message(), HasSubstr("level"));
}

TEST(GravityAlignment, RejectsBadInput) {
  EXPECT_EQ(estimateGravityAlignment(std::span<const PosedDepthView>()).status().code(),
            ErrorCode::kInvalidArgument);
  SyntheticScene scene = makeScene(0.0);
  auto views = scene.finish();
  std::vector<PosedDepthView> bad(views.begin(), views.end());
  bad[1].depth.width_px = 100;
  EXPECT_EQ(estimateGravityAlignment(std::span<const PosedDepthView>(bad)).status().code(),
            ErrorCode::kSizeMismatch);
  bad = {views.begin(), views.end()};
  bad[0].T_W_C(0, 0) = 2.0;
  EXPECT_EQ(estimateGravityAlignment(std::span<const PosedDepthView>(bad)).status().code(),
            ErrorCode::kBadPose);
  bad = {views.begin(), views.end()};
  std::vector<float> empty(static_cast<std::size_t>(320) * 240, 0.0f);
  for (auto& v : bad) v.depth.depth_m = empty.data();
  auto none = estimateGravityAlignment(std::span<const PosedDepthView>(bad));
  EXPECT_EQ(none.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(none.status().message(), HasSubstr("depth readings"));
  GravityAlignmentConfig config;
  config.pixel_stride = 0;
  EXPECT_EQ(estimateGravityAlignment(views, config).status().code(), ErrorCode::kInvalidArgument);
}

struct RealCheck {
  GravityAlignment alignment;
  double fraction_near_floor = 0.0;  ///< Points with |z_M| < 5 cm.
  double fraction_below = 0.0;       ///< Points with z_M < -10 cm.
};

RealCheck alignRealFolder(RgbdFormat format, const std::filesystem::path& dir) {
  RealCheck check;
  auto seq = RgbdSequence::open(format, dir);
  EXPECT_TRUE(seq) << seq.status().toString();
  if (!seq) return check;
  std::vector<RgbdFrameData> frames;
  for (std::size_t i = 0; i < seq->size(); ++i) {
    auto f = seq->frame(i);
    EXPECT_TRUE(f) << f.status().toString();
    if (f) frames.push_back(std::move(*f));
  }
  auto result = estimateGravityAlignment(std::span<const RgbdFrameData>(frames));
  EXPECT_TRUE(result) << result.status().toString();
  if (!result) return check;
  check.alignment = *result;
  // Independent of the estimator's own statistics: transform every 8th pixel by T_M_W * T_W_C.
  std::size_t total = 0, near = 0, below = 0;
  for (const RgbdFrameData& f : frames) {
    const Eigen::Matrix4d T_M_C = result->T_M_W * f.T_W_C;
    for (int v = 0; v < f.height_px; v += 8) {
      for (int u = 0; u < f.width_px; u += 8) {
        const double z = f.depth_m[static_cast<std::size_t>(v) * f.width_px + u];
        if (!(z > 0.1 && z < 8.0)) continue;
        const Eigen::Vector4d p_C((u - f.intrinsics.cx_px) * z / f.intrinsics.fx_px,
                                  (v - f.intrinsics.cy_px) * z / f.intrinsics.fy_px, z, 1.0);
        const double z_M = (T_M_C * p_C).z();
        ++total;
        if (std::abs(z_M) < 0.05) ++near;
        if (z_M < -0.10) ++below;
      }
    }
  }
  check.fraction_near_floor = static_cast<double>(near) / static_cast<double>(total);
  check.fraction_below = static_cast<double>(below) / static_cast<double>(total);
  return check;
}

TEST(GravityAlignmentReal, Slambook2DiningRoom) {
  const RealCheck c = alignRealFolder(RgbdFormat::kSlambook2, test_support::slambook2Dir());
  const GravityAlignment& a = c.alignment;
  ASSERT_EQ(a.camera_height_m.size(), 5u);
  EXPECT_TRUE(a.floor_from_plane);
  for (double h : a.camera_height_m) {
    EXPECT_GT(h, 0.3);
    EXPECT_LT(h, 2.5);
  }
  EXPECT_GT(c.fraction_near_floor, 0.05);
  EXPECT_LT(c.fraction_below, 0.02);
  // slambook2's world is the first camera's: y down, so up is close to -y.
  EXPECT_GT(-a.up_W.y(), std::cos(25.0 * M_PI / 180.0));
  std::printf("slambook2: up_W (%.4f %.4f %.4f), floor rms %.4f m, inliers %zu / %zu, heights",
              a.up_W.x(), a.up_W.y(), a.up_W.z(), a.floor_rms_m, a.floor_inliers, a.points_used);
  for (double h : a.camera_height_m) std::printf(" %.3f", h);
  std::printf(", near floor %.3f, below %.4f\n", c.fraction_near_floor, c.fraction_below);
}

TEST(GravityAlignmentReal, IclNuimLivingRoom) {
  const RealCheck c = alignRealFolder(RgbdFormat::kOpen3d, test_support::open3dDir());
  const GravityAlignment& a = c.alignment;
  ASSERT_EQ(a.camera_height_m.size(), 5u);
  EXPECT_TRUE(a.floor_from_plane);
  for (double h : a.camera_height_m) {
    EXPECT_GT(h, 0.3);
    EXPECT_LT(h, 2.5);
  }
  EXPECT_GT(c.fraction_near_floor, 0.05);
  EXPECT_LT(c.fraction_below, 0.02);
  // ICL-NUIM's world is y up.
  EXPECT_GT(a.up_W.y(), std::cos(10.0 * M_PI / 180.0));
  std::printf("iclnuim: up_W (%.4f %.4f %.4f), floor rms %.4f m, inliers %zu / %zu, heights",
              a.up_W.x(), a.up_W.y(), a.up_W.z(), a.floor_rms_m, a.floor_inliers, a.points_used);
  for (double h : a.camera_height_m) std::printf(" %.3f", h);
  std::printf(", near floor %.3f, below %.4f\n", c.fraction_near_floor, c.fraction_below);
}

}  // namespace
}  // namespace divnav::io
