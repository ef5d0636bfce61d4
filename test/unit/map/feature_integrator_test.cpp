#include "divnav/integrators/feature_integrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <set>

#include "divnav/map/belief_map.hpp"
#include "reference_integrator.hpp"
#include "synthetic_frames.hpp"

namespace divnav {
namespace {

using testing::levelCameraPose;
using testing::makeWallFrame;

const GridGeometry kGrid{600, 600, 0.1};

/// All patches equal to one vector: the cell's mean feature must then be that unit vector.
void setUniformPatches(testing::SyntheticFrame& f, int dim) {
  for (std::size_t i = 0; i < f.patches.size(); ++i) f.patches[i] = static_cast<float>(i % dim + 1);
}

TEST(FeatureIntegrator, WallInFrontOfLevelCamera) {
  const int dim = 8;
  auto frame = makeWallFrame(64, 48, 2.05f, levelCameraPose(0, 0, 1.6, 0.0), 4, 4, dim, 1);
  setUniformPatches(frame, dim);
  FeatureIntegrator integrator(kGrid, dim, IntegrationConfig::oneMapReleased());
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  ASSERT_GT(m.size(), 0u);
  // Every pixel lands at x = 2.05 m -> column 320; y spans +-2.05 m.
  std::set<int> rows;
  const double expected_c = std::exp(-std::pow((1.0 - 2.05) / 1.5, 2) / 3.0);
  double norm = 0;
  for (int k = 0; k < dim; ++k) norm += (k + 1.0) * (k + 1.0);
  norm = std::sqrt(norm);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const CellIndex c = kGrid.fromLinear(m.cell_index[i]);
    EXPECT_EQ(c.ix, 320);
    rows.insert(c.iy);
    EXPECT_NEAR(m.precision[i], expected_c, 1e-6);
    EXPECT_EQ(m.obstacle[i], 1.0f);  // the wall crosses the obstacle band in every column
    EXPECT_NEAR(m.obstacle_weight[i], expected_c, 1e-6);
    for (int k = 0; k < dim; ++k) EXPECT_NEAR(m.features[i * dim + k], (k + 1) / norm, 1e-6);
    if (i > 0) {
      EXPECT_LT(m.cell_index[i - 1], m.cell_index[i]);  // ascending
    }
  }
  // y = -(u - cx) d / fx spans +-31.5 * 2.05 / 32 = +-2.018 m: cells -21 .. 20.
  EXPECT_EQ(static_cast<int>(rows.size()), 42);
  EXPECT_EQ(integrator.lastStats().weighted_pixels, 64 * 48);
  EXPECT_EQ(integrator.lastStats().hole_pixels, 0);
}

TEST(FeatureIntegrator, YawRotatesTheMeasurement) {
  const int dim = 4;
  auto frame = makeWallFrame(32, 24, 3.05f, levelCameraPose(0, 0, 1.6, M_PI / 2), 3, 3, dim, 2);
  IntegrationConfig cfg = IntegrationConfig::oneMapReleased();
  cfg.hole_depth_m = 0.0;  // the lowest rows read below the floor; keep every point on the wall
  FeatureIntegrator integrator(kGrid, dim, cfg);
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  for (std::size_t i = 0; i < m.size(); ++i) EXPECT_EQ(kGrid.fromLinear(m.cell_index[i]).iy, 330);
}

/// Depth image of the floor plane z = 0 seen by camera T_W_C.
std::vector<float> floorDepth(const CameraIntrinsics& k, const Eigen::Matrix4d& T_W_C) {
  std::vector<float> depth(static_cast<std::size_t>(k.width_px) * k.height_px, 0.0f);
  const Eigen::Matrix3d R = T_W_C.topLeftCorner<3, 3>();
  const double cam_z = T_W_C(2, 3);
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u) {
      const Eigen::Vector3d ray =
          R * Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
      if (ray.z() < -1e-6) depth[v * k.width_px + u] = static_cast<float>(-cam_z / ray.z());
    }
  return depth;
}

TEST(FeatureIntegrator, FullSixDofPoseOnAFloor) {
  // Camera 1.2 m up, pitched 35 deg down and rolled 10 deg: with the full pose every point lies on
  // the floor (no obstacles, no holes). A yaw-only projection would put points far below it.
  const int dim = 4;
  Eigen::Matrix4d T = levelCameraPose(1.0, -2.0, 1.2, 0.3);
  const Eigen::Matrix3d R_pitch =
      Eigen::AngleAxisd(-35.0 * M_PI / 180, Eigen::Vector3d::UnitX()).matrix();
  const Eigen::Matrix3d R_roll =
      Eigen::AngleAxisd(10.0 * M_PI / 180, Eigen::Vector3d::UnitZ()).matrix();
  T.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>() * R_pitch * R_roll;
  auto frame = makeWallFrame(80, 60, 1.0f, T, 5, 5, dim, 3);
  frame.depth_m = floorDepth(frame.input.intrinsics, T);
  frame.bind(80, 60, 5, 5, dim);
  IntegrationConfig cfg = IntegrationConfig::oneMapReleased();
  FeatureIntegrator integrator(kGrid, dim, cfg);
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  ASSERT_GT(m.size(), 10u);
  EXPECT_EQ(integrator.lastStats().obstacle_pixels, 0);
  EXPECT_EQ(integrator.lastStats().hole_pixels, 0);
  for (float o : m.obstacle) EXPECT_EQ(o, 0.0f);
  // Points are ahead of the camera along its yaw (0.3 rad).
  for (std::size_t i = 0; i < m.size(); ++i) {
    const CellIndex c = kGrid.fromLinear(m.cell_index[i]);
    const double dx = kGrid.centerX(c.ix) - 1.0, dy = kGrid.centerY(c.iy) + 2.0;
    EXPECT_GT(dx * std::cos(0.3) + dy * std::sin(0.3), 0.0);
  }
}

TEST(FeatureIntegrator, HoleBelowTheFloorMarksTheFloorCrossing) {
  // Level camera 1.0 m up looking at a wall 3 m away, but the wall's lower rows read a point 0.5 m
  // below the floor (a stair down): those pixels become obstacles where their rays cross z = 0.
  const int dim = 4;
  auto frame = makeWallFrame(32, 32, 3.0f, levelCameraPose(0, 0, 1.0, 0.0), 2, 2, dim, 4);
  IntegrationConfig cfg = IntegrationConfig::oneMapReleased();
  FeatureIntegrator integrator(kGrid, dim, cfg);
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  EXPECT_GT(integrator.lastStats().hole_pixels, 0);  // rows with z < -0.1 m
  bool hole_cell_closer = false;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const CellIndex c = kGrid.fromLinear(m.cell_index[i]);
    if (c.ix < 329 && m.obstacle[i] == 1.0f) hole_cell_closer = true;
  }
  EXPECT_TRUE(hole_cell_closer);
}

testing::SyntheticFrame clutteredFrame(int w, int h, int rows, int cols, int dim,
                                       std::uint32_t seed, const Eigen::Matrix4d& T) {
  auto f = makeWallFrame(w, h, 1.0f, T, rows, cols, dim, seed);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float n = testing::hashUniform(seed * 1000003ull + v * w + u);
      float d = 1.5f + 0.8f * std::sin(u * 0.11f) + 0.5f * std::cos(v * 0.07f) + 0.05f * n;
      if ((u * 7 + v * 3) % 97 == 0) d = std::numeric_limits<float>::quiet_NaN();
      if ((u + v * 5) % 113 == 0) d = 0.0f;
      if (u > w - 6 && v < 5) d = std::numeric_limits<float>::infinity();
      f.depth_m[v * w + u] = d;
    }
  return f;
}

void expectMatchesReference(const IntegrationConfig& cfg) {
  const int dim = 16;
  Eigen::Matrix4d T = levelCameraPose(0.4, -0.3, 0.9, 0.7);
  T.topLeftCorner<3, 3>() =
      T.topLeftCorner<3, 3>() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).matrix();
  auto frame = clutteredFrame(96, 72, 6, 8, dim, 11, T);
  FeatureIntegrator integrator(kGrid, dim, cfg);
  CellMeasurements fast;
  ASSERT_TRUE(integrator.integrate(frame.input, fast).isOk());
  const CellMeasurements ref = testing::integrateReference(frame.input, kGrid, dim, cfg);
  ASSERT_EQ(fast.cell_index, ref.cell_index);
  ASSERT_GT(fast.size(), 20u);
  for (std::size_t i = 0; i < fast.size(); ++i) {
    EXPECT_NEAR(fast.precision[i], ref.precision[i], 1e-5 * (1 + ref.precision[i]));
    EXPECT_EQ(fast.obstacle[i], ref.obstacle[i]);
    EXPECT_NEAR(fast.obstacle_weight[i], ref.obstacle_weight[i], 1e-5);
    for (int k = 0; k < dim; ++k)
      EXPECT_NEAR(fast.features[i * dim + k], ref.features[i * dim + k], 2e-5);
  }
}

TEST(FeatureIntegrator, MatchesDenseReferenceBlurOff) {
  expectMatchesReference(IntegrationConfig::oneMapReleased());
}

TEST(FeatureIntegrator, MatchesDenseReferenceBlurOn) {
  IntegrationConfig cfg = IntegrationConfig::simulation();
  cfg.depth_factor = 0.3;  // wide kernels so the blur reaches neighbours at these short ranges
  expectMatchesReference(cfg);
}

TEST(FeatureIntegrator, CholmodBackendMatchesCsr) {
  const int dim = 32;
  auto frame = clutteredFrame(64, 48, 4, 4, dim, 5, levelCameraPose(0, 0, 1.0, 0.1));
  IntegrationConfig a = IntegrationConfig::simulation();
  IntegrationConfig b = a;
  b.backend = SparseBackend::kCholmod;
  FeatureIntegrator ia(kGrid, dim, a), ib(kGrid, dim, b);
  CellMeasurements ma, mb;
  ASSERT_TRUE(ia.integrate(frame.input, ma).isOk());
  ASSERT_TRUE(ib.integrate(frame.input, mb).isOk());
  ASSERT_EQ(ma.cell_index, mb.cell_index);
  for (std::size_t i = 0; i < ma.features.size(); ++i)
    EXPECT_NEAR(ma.features[i], mb.features[i], 1e-6);
}

TEST(FeatureIntegrator, BlurSpreadsTheMeasurement) {
  const int dim = 4;
  auto frame = makeWallFrame(32, 24, 3.05f, levelCameraPose(0, 0, 1.6, 0.0), 2, 2, dim, 6);
  IntegrationConfig on = IntegrationConfig::simulation();
  on.depth_factor = 0.05;  // sigma = 3 m * 0.05 / 0.1 = 1.5 cells
  on.hole_depth_m = 0.0;
  IntegrationConfig off = IntegrationConfig::oneMapReleased();
  off.hole_depth_m = 0.0;
  FeatureIntegrator off_i(kGrid, dim, off), on_i(kGrid, dim, on);
  CellMeasurements off_m, on_m;
  ASSERT_TRUE(off_i.integrate(frame.input, off_m).isOk());
  ASSERT_TRUE(on_i.integrate(frame.input, on_m).isOk());
  EXPECT_GT(on_m.size(), off_m.size());
  std::set<int> columns;
  for (int idx : on_m.cell_index) columns.insert(kGrid.fromLinear(idx).ix);
  EXPECT_EQ(columns, (std::set<int>{328, 329, 330, 331, 332}));  // +-2 cells around x = 3.05 m
}

TEST(FeatureIntegrator, BlurWeightsByHand) {
  // One column of source cells at x = 3.05 m (ix 330). With half-width 2 and depth_factor 0.05 the
  // neighbour one column out receives, for each source row at the same iy, the fraction
  // exp(-1 / (2 sigma^2)) / K(sigma) of that cell's precision, sigma = range * 0.05 / 0.1 cells at
  // the destination cell, K the sum over the 5 x 5 window. Check it for the cell straight ahead.
  const int dim = 4;
  auto frame = makeWallFrame(32, 24, 3.05f, levelCameraPose(0, 0, 1.6, 0.0), 2, 2, dim, 6);
  IntegrationConfig cfg = IntegrationConfig::simulation();
  cfg.depth_factor = 0.05;
  cfg.hole_depth_m = 0.0;
  IntegrationConfig off = cfg;
  off.blur_radius_m = 0.0;
  FeatureIntegrator blurred(kGrid, dim, cfg), plain(kGrid, dim, off);
  CellMeasurements mb, mp;
  ASSERT_TRUE(blurred.integrate(frame.input, mb).isOk());
  ASSERT_TRUE(plain.integrate(frame.input, mp).isOk());
  auto precisionAt = [](const CellMeasurements& m, int linear) {
    for (std::size_t i = 0; i < m.size(); ++i)
      if (m.cell_index[i] == linear) return static_cast<double>(m.precision[i]);
    return -1.0;
  };
  const int iy = 300;  // y in [0, 0.1): straight ahead
  const double range = std::hypot(kGrid.centerX(331), kGrid.centerY(iy));
  const double sigma = range * 0.05 / 0.1;
  double K = 0.0;
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) K += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
  double expected = 0.0;
  for (int dy = -2; dy <= 2; ++dy) {
    const double c_src = precisionAt(mp, kGrid.linear({330, iy + dy}));
    if (c_src < 0) continue;
    expected += std::exp(-(1 + dy * dy) / (2 * sigma * sigma)) / K * c_src;
  }
  EXPECT_NEAR(precisionAt(mb, kGrid.linear({331, iy})), expected, 1e-6);
  EXPECT_GT(expected, 0.05);
}

TEST(FeatureIntegrator, RejectsBadFramesAndTheMapStaysUnchanged) {
  const int dim = 4;
  BeliefMapConfig mc;
  mc.feature_dim = dim;
  auto map = std::move(*BeliefMap::create(mc));
  FeatureIntegrator integrator(mc.grid, dim, IntegrationConfig::simulation());
  auto good = makeWallFrame(32, 24, 2.0f, levelCameraPose(0, 0, 1.5, 0.0), 2, 2, dim, 7);
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(good.input, m).isOk());
  ASSERT_TRUE(map.integrate(m).isOk());
  const auto generation = map.generation();
  std::vector<float> before;
  map.densePrecision(before);

  auto expectRejected = [&](const FrameInput& in, ErrorCode code) {
    CellMeasurements out;
    out.cell_index.push_back(1);
    const Status s = integrator.integrate(in, out);
    EXPECT_EQ(s.code(), code) << s.toString();
    EXPECT_EQ(out.size(), 0u);
    if (s.isOk()) {
      ASSERT_TRUE(map.integrate(out).isOk());
    }
  };
  FrameInput in = good.input;
  in.T_W_C(0, 3) = std::numeric_limits<double>::quiet_NaN();
  expectRejected(in, ErrorCode::kNonFinite);
  in = good.input;
  in.T_W_C.topLeftCorner<3, 3>() *= 1.1;
  expectRejected(in, ErrorCode::kBadPose);
  in = good.input;
  in.intrinsics.width_px = 320;
  expectRejected(in, ErrorCode::kSizeMismatch);
  in = good.input;
  in.intrinsics.fx_px = 0.0;
  expectRejected(in, ErrorCode::kInvalidArgument);
  in = good.input;
  in.patches.dim = 3;
  expectRejected(in, ErrorCode::kSizeMismatch);
  in = good.input;
  in.depth.depth_m = nullptr;
  expectRejected(in, ErrorCode::kInvalidArgument);
  auto nan_patch = good;
  nan_patch.patches[5] = std::numeric_limits<float>::quiet_NaN();
  nan_patch.bind(32, 24, 2, 2, dim);
  expectRejected(nan_patch.input, ErrorCode::kNonFinite);

  EXPECT_EQ(map.generation(), generation);
  std::vector<float> after;
  map.densePrecision(after);
  EXPECT_EQ(before, after);
}

TEST(FeatureIntegrator, InvalidDepthPixelsAreSkipped) {
  const int dim = 4;
  auto frame = makeWallFrame(20, 10, 2.0f, levelCameraPose(0, 0, 1.5, 0.0), 2, 2, dim, 8);
  frame.depth_m[0] = std::numeric_limits<float>::quiet_NaN();
  frame.depth_m[1] = std::numeric_limits<float>::infinity();
  frame.depth_m[2] = -1.0f;
  frame.depth_m[3] = 0.0f;
  frame.depth_m[4] = 1000.0f;
  FeatureIntegrator integrator(kGrid, dim, IntegrationConfig::simulation());
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  EXPECT_EQ(integrator.lastStats().valid_depth_pixels, 200 - 5);
  for (float v : m.features) EXPECT_TRUE(std::isfinite(v));

  std::fill(frame.depth_m.begin(), frame.depth_m.end(), std::numeric_limits<float>::quiet_NaN());
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  EXPECT_EQ(m.size(), 0u);
}

TEST(FeatureIntegrator, OutOfMapPixelsAreCountedNotWrapped) {
  const int dim = 4;
  GridGeometry small{20, 20, 0.1};  // 2 x 2 m
  auto frame = makeWallFrame(16, 12, 5.0f, levelCameraPose(0, 0, 1.0, 0.0), 2, 2, dim, 9);
  FeatureIntegrator integrator(small, dim, IntegrationConfig::simulation());
  CellMeasurements m;
  ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
  EXPECT_EQ(m.size(), 0u);
  EXPECT_EQ(integrator.lastStats().out_of_map_pixels, integrator.lastStats().weighted_pixels);
}

}  // namespace
}  // namespace divnav
