#include "divnav/integrators/pixel_weights.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

std::vector<float> weightsOf(const std::vector<float>& depth, int w, int h,
                             const IntegrationConfig& cfg = {}) {
  const auto k = CameraIntrinsics::fromHorizontalFov(w, h, 90.0);
  PixelWeightScratch scratch;
  std::vector<float> out;
  computePixelWeights({depth.data(), w, h}, k, cfg, scratch, out);
  return out;
}

TEST(PixelWeights, ConstantDepthIsTheDistanceTermOnly) {
  const std::vector<float> depth(32 * 24, 2.5f);
  const auto s = weightsOf(depth, 32, 24);
  // g = 0: s = exp(-((1.0 - 2.5) / 1.5)^2 / 3) = exp(-1/3).
  for (float v : s) ASSERT_NEAR(v, std::exp(-1.0 / 3.0), 1e-6);
}

TEST(PixelWeights, DepthStepByHand) {
  // 64 x 32, 90 deg HFOV: fx = 32, so fx / W = 0.5. Left half 1 m, right half 2 m.
  const int w = 64, h = 32;
  std::vector<float> depth(w * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) depth[v * w + u] = u < 32 ? 1.0f : 2.0f;
  const auto s = weightsOf(depth, w, h);
  // Min-pool: columns <= 36 see a 1 m pixel within +-5, so the pooled step lies between 36 and 37.
  // Central differences there are 0.5 per pixel, / 0.5 -> g = 1 at columns 36 and 37; the max-pool
  // spreads g = 1 over columns 31..42.
  const double tanh_term = 1.0 - std::tanh(0.2);
  const double two_m = std::exp(-std::pow((1.0 - 2.0) / 1.5, 2) / 3.0);
  EXPECT_NEAR(s[16 * w + 33], tanh_term * two_m, 1e-6);
  EXPECT_NEAR(s[16 * w + 40], tanh_term * two_m, 1e-6);
  EXPECT_NEAR(s[16 * w + 42], tanh_term * two_m, 1e-6);
  EXPECT_NEAR(s[16 * w + 43], two_m, 1e-6);
  EXPECT_NEAR(s[16 * w + 50], two_m, 1e-6);
  EXPECT_NEAR(s[16 * w + 31], tanh_term, 1e-6);         // d = d_opt but within the spread gradient
  EXPECT_NEAR(s[16 * w + 30], 1.0, 1e-6);               // d = d_opt, g = 0
  EXPECT_NEAR(s[0 * w + 40], tanh_term * two_m, 1e-6);  // the top row (one-sided differences)
}

TEST(PixelWeights, InvalidPixelsGetZeroAndLowerTheirNeighbours) {
  const int w = 40, h = 30;
  std::vector<float> depth(w * h, 1.0f);
  depth[15 * w + 20] = std::numeric_limits<float>::quiet_NaN();
  depth[15 * w + 21] = 0.0f;
  depth[15 * w + 22] = -3.0f;
  depth[5 * w + 5] = std::numeric_limits<float>::infinity();
  depth[25 * w + 35] = 50.0f;  // beyond max range (10 m)
  const auto s = weightsOf(depth, w, h);
  EXPECT_EQ(s[15 * w + 20], 0.0f);
  EXPECT_EQ(s[15 * w + 21], 0.0f);
  EXPECT_EQ(s[15 * w + 22], 0.0f);
  EXPECT_EQ(s[5 * w + 5], 0.0f);
  EXPECT_EQ(s[25 * w + 35], 0.0f);
  // A hole pulls the min-pool to 0: nearby pixels see a gradient and weigh less than 1.
  EXPECT_LT(s[15 * w + 17], 0.99f);
  EXPECT_NEAR(s[2 * w + 38], 1.0f, 1e-6);  // far from everything
  for (float v : s) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
  }
}

// Issue 10, defect 6c: +inf (no return) stays in the pooling, as in OneMap's evaluation code. A
// region of +inf at least a pooling window wide keeps an infinite min-pool; the gradient next to
// it is inf (or NaN), and every pixel whose max-pool window reaches it gets weight 0. A lone +inf
// pixel leaves the min-pool finite and its neighbours alone.
TEST(PixelWeights, NoReturnRegionsZeroTheirNeighboursAsOneMap) {
  const int w = 60, h = 40;
  std::vector<float> depth(w * h, 1.0f);  // d = d_opt: weight 1 where the gradient is 0
  for (int v = 0; v < h; ++v) {
    for (int u = 40; u < w; ++u) depth[v * w + u] = std::numeric_limits<float>::infinity();
  }
  depth[20 * w + 10] = std::numeric_limits<float>::infinity();  // a lone pixel with no return
  const auto s = weightsOf(depth, w, h);
  // Min-pool +inf from u = 45 (window 40..50); gradient inf from u = 44; max-pool from u = 39.
  for (int v : {0, 20, h - 1}) {
    EXPECT_NEAR(s[v * w + 38], 1.0f, 1e-6) << v;
    EXPECT_EQ(s[v * w + 39], 0.0f) << v;
    EXPECT_EQ(s[v * w + 43], 0.0f) << v;
    EXPECT_EQ(s[v * w + 45], 0.0f) << v;  // no reading
  }
  EXPECT_EQ(s[20 * w + 10], 0.0f);
  EXPECT_NEAR(s[20 * w + 11], 1.0f, 1e-6);
  EXPECT_NEAR(s[21 * w + 10], 1.0f, 1e-6);
  for (float v : s) ASSERT_TRUE(std::isfinite(v));
  // A gradient factor of 0 (no gradient term) still drops those pixels instead of making NaN.
  IntegrationConfig flat;
  flat.gradient_factor = 0.0;
  PixelWeightScratch scratch;
  std::vector<float> f;
  computePixelWeights({depth.data(), w, h}, CameraIntrinsics::fromHorizontalFov(w, h, 79.0), flat,
                      scratch, f);
  EXPECT_EQ(f[20 * w + 39], 0.0f);
  for (float v : f) ASSERT_TRUE(std::isfinite(v));
}

TEST(PixelWeights, OptimisedEqualsReferenceBitwise) {
  const int w = 97, h = 61;  // odd sizes, borders matter
  std::vector<float> depth(w * h);
  for (int i = 0; i < w * h; ++i) {
    const float r = testing::hashUniform(i);
    depth[i] = 0.5f + 3.0f * (r + 1.0f);
    if (i % 53 == 0) depth[i] = std::numeric_limits<float>::quiet_NaN();
    if (i % 71 == 0) depth[i] = 0.0f;
    if (i % 89 == 0) depth[i] = std::numeric_limits<float>::infinity();
  }
  const auto k = CameraIntrinsics::fromHorizontalFov(w, h, 79.0);
  IntegrationConfig cfg;
  PixelWeightScratch scratch;
  std::vector<float> fast, ref;
  computePixelWeights({depth.data(), w, h}, k, cfg, scratch, fast);
  computePixelWeightsReference({depth.data(), w, h}, k, cfg, ref);
  ASSERT_EQ(fast.size(), ref.size());
  for (std::size_t i = 0; i < fast.size(); ++i) ASSERT_EQ(fast[i], ref[i]) << i;
}

}  // namespace
}  // namespace divnav
