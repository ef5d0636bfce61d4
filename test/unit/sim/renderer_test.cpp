// SIMULATION ONLY: ray-cast rendering: geometry, determinism, noise.
#include "divnav/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "divnav/sim/agent.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_random.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

/// Distance from p to the surface of the nearest part of an instance.
double distanceToSurface(const Instance& inst, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const Box& b : inst.parts) {
    const double out = b.distanceTo(p);
    double d = out;
    if (out == 0.0) {  // inside: distance to the nearest face
      const Eigen::Vector3d lo = p - b.min_m, hi = b.max_m - p;
      d = std::min(lo.minCoeff(), hi.minCoeff());
    }
    best = std::min(best, d);
  }
  return best;
}

std::uint64_t hashFrame(const SimFrame& f) {
  std::uint64_t h = 1469598103934665603ULL;
  const auto mix = [&](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  };
  mix(f.depth_m.data(), f.depth_m.size() * sizeof(float));
  mix(f.instance_id.data(), f.instance_id.size() * sizeof(std::uint32_t));
  mix(f.rgb.data(), f.rgb.size());
  return h;
}

TEST(Renderer, DepthOfAWallStraightAhead) {
  const Scene s = testing::makeEmptyRoom();
  auto r = Renderer::create(s, RendererConfig{});
  ASSERT_TRUE(r.hasValue());
  SimFrame f;
  // Camera at x = 3.95 looking +x: the east wall's inner face is at x = 5.95, 2 m ahead.
  ASSERT_TRUE(r->render(cameraPose({3.95, 2.0, 0.0}, AgentConfig{}), f).isOk());
  const int w = f.width_px, h = f.height_px;
  // The four centre pixels straddle the optical axis: all 2 m along z.
  EXPECT_NEAR(f.depth_m[static_cast<std::size_t>(h / 2) * w + w / 2], 2.0, 1e-5);
  EXPECT_EQ(f.instance_id[static_cast<std::size_t>(h / 2) * w + w / 2], 3u);  // wall
  // Bottom rows see the floor, top rows the wall or ceiling.
  EXPECT_EQ(f.instance_id[static_cast<std::size_t>(h - 1) * w + w / 2], 1u);
  // Depth is along the optical axis: the wall is flat, so a row of wall pixels has one depth.
  for (int u = 0; u < w; ++u) {
    const std::size_t i = static_cast<std::size_t>(h / 2) * w + u;
    if (f.instance_id[i] == 3u) {
      EXPECT_NEAR(f.depth_m[i], 2.0, 1e-4) << "u=" << u;
    }
  }
}

TEST(Renderer, BackProjectedDepthLandsOnTheLabelledInstance) {
  auto scene = generateScene(11);
  ASSERT_TRUE(scene.hasValue());
  auto r = Renderer::create(*scene, RendererConfig{});
  ASSERT_TRUE(r.hasValue());
  Agent agent(*scene, AgentConfig{});
  SimRandom rng(5);
  SimFrame f;
  int checked = 0, frames = 0;
  for (int attempt = 0; attempt < 400 && frames < 12; ++attempt) {
    const auto& room = scene->rooms[rng.index(scene->rooms.size())];
    const AgentPose p{rng.uniform(room.x_min_m, room.x_max_m),
                      rng.uniform(room.y_min_m, room.y_max_m), rng.uniform(-M_PI, M_PI)};
    if (!agent.isFree(p.x_m, p.y_m)) continue;
    const Eigen::Matrix4d T = cameraPose(p, AgentConfig{});
    ASSERT_TRUE(r->render(T, f).isOk());
    ++frames;
    const auto& k = f.intrinsics;
    for (int v = 0; v < f.height_px; v += 7) {
      for (int u = 0; u < f.width_px; u += 7) {
        const std::size_t i = static_cast<std::size_t>(v) * f.width_px + u;
        const float d = f.depth_m[i];
        if (!std::isfinite(d) || d <= 0.0f) continue;
        const Eigen::Vector3d p_C(d * (u - k.cx_px) / k.fx_px, d * (v - k.cy_px) / k.fy_px, d);
        const Eigen::Vector3d p_W = T.topLeftCorner<3, 3>() * p_C + T.block<3, 1>(0, 3);
        const Instance* inst = scene->findInstance(f.instance_id[i]);
        ASSERT_NE(inst, nullptr);
        EXPECT_LT(distanceToSurface(*inst, p_W), 0.01)
            << inst->category << " #" << inst->id << " at pixel " << u << "," << v;
        ++checked;
      }
    }
  }
  EXPECT_EQ(frames, 12);
  EXPECT_GT(checked, 5000);
}

TEST(Renderer, SameSeedSameFrames) {
  RendererConfig c;
  c.depth_noise_std_per_m = 0.01;
  c.dropout_probability = 0.02;
  std::uint64_t hashes[2][3];
  for (int run = 0; run < 2; ++run) {
    auto scene = generateScene(4);
    ASSERT_TRUE(scene.hasValue());
    auto r = Renderer::create(*scene, c);
    ASSERT_TRUE(r.hasValue());
    const auto& room = scene->rooms[0];
    SimFrame f;
    for (int k = 0; k < 3; ++k) {
      const AgentPose p{0.5 * (room.x_min_m + room.x_max_m), 0.5 * (room.y_min_m + room.y_max_m),
                        k * 0.8};
      ASSERT_TRUE(r->render(cameraPose(p, AgentConfig{}), f).isOk());
      hashes[run][k] = hashFrame(f);
    }
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(hashes[0][k], hashes[1][k]);
  EXPECT_NE(hashes[0][0], hashes[0][1]);
}

TEST(Renderer, NoiseAndDropoutsFollowTheConfig) {
  const Scene s = testing::makeEmptyRoom();
  RendererConfig clean_c, noisy_c;
  noisy_c.depth_noise_std_per_m = 0.02;
  noisy_c.dropout_probability = 0.1;
  auto clean = Renderer::create(s, clean_c);
  auto noisy = Renderer::create(s, noisy_c);
  ASSERT_TRUE(clean.hasValue() && noisy.hasValue());
  const Eigen::Matrix4d T = cameraPose({1.0, 2.0, 0.0}, AgentConfig{});
  SimFrame a, b;
  ASSERT_TRUE(clean->render(T, a).isOk());
  ASSERT_TRUE(noisy->render(T, b).isOk());
  int dropped = 0, valid = 0;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < a.depth_m.size(); ++i) {
    EXPECT_EQ(a.instance_id[i], b.instance_id[i]);
    if (!std::isfinite(a.depth_m[i])) continue;
    if (b.depth_m[i] == 0.0f) {
      ++dropped;
      continue;
    }
    if (!std::isfinite(b.depth_m[i])) continue;
    const double rel = (b.depth_m[i] - a.depth_m[i]) / a.depth_m[i];
    sum_sq += rel * rel;
    ++valid;
  }
  const double n = static_cast<double>(a.depth_m.size());
  EXPECT_NEAR(dropped / n, 0.1, 0.01);
  EXPECT_NEAR(std::sqrt(sum_sq / valid), 0.02, 0.002);
}

TEST(Renderer, RejectsBadPosesAndConfigs) {
  const Scene s = testing::makeEmptyRoom();
  auto r = Renderer::create(s, RendererConfig{});
  ASSERT_TRUE(r.hasValue());
  SimFrame f;
  Eigen::Matrix4d T = cameraPose({1, 1, 0}, AgentConfig{});
  T(0, 0) = 2.0;
  EXPECT_EQ(r->render(T, f).code(), ErrorCode::kBadPose);
  EXPECT_TRUE(f.depth_m.empty());
  RendererConfig c;
  c.camera.hfov_deg = 0.0;
  EXPECT_EQ(Renderer::create(s, c).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(Renderer::create(Scene{}, RendererConfig{}).status().code(),
            ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav::sim
