#pragma once
/// Hand-made frames for tests: a camera in front of a wall, deterministic patch grids.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "divnav/integrators/feature_integrator.hpp"

namespace divnav::testing {

/// Owns the buffers a FrameInput points to.
struct SyntheticFrame {
  std::vector<float> depth_m;
  std::vector<float> patches;
  FrameInput input;
  void bind(int width, int height, int grid_rows, int grid_cols, int dim);
};

/// Camera at (x, y, height_m) with yaw (rad) about world z, optical axis horizontal, looking at
/// a fronto-parallel wall at distance wall_m (constant depth).
Eigen::Matrix4d levelCameraPose(double x_m, double y_m, double height_m, double yaw_rad);

/// A frame of constant depth with the given pose; patches filled by `seed` (deterministic,
/// values in [-1, 1]); intrinsics for a 90 deg HFOV camera.
SyntheticFrame makeWallFrame(int width, int height, float depth_m, const Eigen::Matrix4d& T_W_C,
                             int grid_rows, int grid_cols, int dim, std::uint32_t seed);

/// Deterministic pseudo-random float in [-1, 1) from a counter (splitmix-like hash).
float hashUniform(std::uint64_t key);

}  // namespace divnav::testing
