#include "synthetic_frames.hpp"

#include <cmath>

#include "divnav/core/hash_uniform.hpp"

namespace divnav::testing {

float hashUniform(std::uint64_t key) { return divnav::hashUniform(key); }

void SyntheticFrame::bind(int width, int height, int grid_rows, int grid_cols, int dim) {
  input.depth = {depth_m.data(), width, height};
  input.patches = {patches.data(), grid_rows, grid_cols, dim};
}

Eigen::Matrix4d levelCameraPose(double x_m, double y_m, double height_m, double yaw_rad) {
  // Camera frame: x right, y down, z forward. World: z up. At yaw 0 the camera looks along +x:
  // z_C -> +x_W, x_C -> -y_W, y_C -> -z_W.
  Eigen::Matrix3d R_level;
  R_level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Matrix3d R_yaw;
  R_yaw << std::cos(yaw_rad), -std::sin(yaw_rad), 0, std::sin(yaw_rad), std::cos(yaw_rad), 0, 0, 0,
      1;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R_yaw * R_level;
  T.block<3, 1>(0, 3) = Eigen::Vector3d(x_m, y_m, height_m);
  return T;
}

SyntheticFrame makeWallFrame(int width, int height, float depth_m, const Eigen::Matrix4d& T_W_C,
                             int grid_rows, int grid_cols, int dim, std::uint32_t seed) {
  SyntheticFrame f;
  f.depth_m.assign(static_cast<std::size_t>(width) * height, depth_m);
  f.patches.resize(static_cast<std::size_t>(grid_rows) * grid_cols * dim);
  for (std::size_t i = 0; i < f.patches.size(); ++i) {
    f.patches[i] = hashUniform((static_cast<std::uint64_t>(seed) << 32) + i);
  }
  f.input.intrinsics = CameraIntrinsics::fromHorizontalFov(width, height, 90.0);
  f.input.T_W_C = T_W_C;
  f.bind(width, height, grid_rows, grid_cols, dim);
  return f;
}

}  // namespace divnav::testing
