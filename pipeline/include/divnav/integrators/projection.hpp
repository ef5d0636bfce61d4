#pragma once
/// @file projection.hpp
/// Per-pixel geometry shared by the integrator and its reference: back-projection with K and the
/// full 6-DoF T_W_C, obstacle/hole classification, and the bilinear patch coefficients.

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/integrators/integration_config.hpp"

namespace divnav {

struct ProjectedPixel {
  Eigen::Vector3d p_W;    ///< Surface point in the world (moved onto the floor for a hole).
  bool obstacle = false;  ///< In the obstacle height band, or a hole edge.
  bool hole = false;
};

/// The world-frame direction of pixel (u, v) per unit depth is R_W_C ((u - cx)/fx, (v - cy)/fy, 1)
/// = column_part(u) + row_part(v), with column_part(u) = ((u - cx)/fx) R.col(0) and
/// row_part(v) = ((v - cy)/fy) R.col(1) + R.col(2). The integrator precomputes both parts once per
/// frame; the reference computes them per pixel with the same arithmetic, so both agree bitwise.
inline Eigen::Vector3d rayColumnPart(int u, const CameraIntrinsics& k,
                                     const Eigen::Matrix3d& R_W_C) {
  return ((u - k.cx_px) / k.fx_px) * R_W_C.col(0);
}
inline Eigen::Vector3d rayRowPart(int v, const CameraIntrinsics& k, const Eigen::Matrix3d& R_W_C) {
  return ((v - k.cy_px) / k.fy_px) * R_W_C.col(1) + R_W_C.col(2);
}

/// Back-projects a pixel with depth d (along the optical axis) given its ray parts, and classifies
/// it: p_W = t_W_C + d * (column_part + row_part), i.e. p_W = R_W_C p_C + t_W_C with
/// p_C = ((u - cx) d / fx, (v - cy) d / fy, d).
inline ProjectedPixel projectPixel(const Eigen::Vector3d& column_part,
                                   const Eigen::Vector3d& row_part, float d,
                                   const Eigen::Vector3d& t_W_C, const IntegrationConfig& c) {
  ProjectedPixel out;
  out.p_W = t_W_C + static_cast<double>(d) * (column_part + row_part);
  const double height_m = out.p_W.z() - c.floor_z_m;
  const double camera_height_m = t_W_C.z() - c.floor_z_m;
  if (c.hole_depth_m > 0.0 && height_m < -c.hole_depth_m && camera_height_m > 0.0) {
    // The ray passes through the floor plane before it hits: mark that crossing.
    const double lambda = camera_height_m / (camera_height_m - height_m);
    out.p_W = t_W_C + lambda * (out.p_W - t_W_C);
    out.obstacle = true;
    out.hole = true;
  } else {
    out.obstacle = height_m > c.obstacle_min_height_m && height_m < c.obstacle_max_height_m;
  }
  return out;
}

/// Convenience form for one pixel (tests, the reference).
inline ProjectedPixel projectPixel(int u, int v, float d, const CameraIntrinsics& k,
                                   const Eigen::Matrix3d& R_W_C, const Eigen::Vector3d& t_W_C,
                                   const IntegrationConfig& c) {
  return projectPixel(rayColumnPart(u, k, R_W_C), rayRowPart(v, k, R_W_C), d, t_W_C, c);
}

/// Bilinear sampling of an n_patches-wide grid at output pixel index i of an n_pixels-wide image,
/// PyTorch interpolate(mode='bilinear', align_corners=False): src = max(0, (i + 0.5) n_p / n_px -
/// 0.5).
struct BilinearTap {
  int i0 = 0;
  int i1 = 0;
  float w1 = 0.0f;  ///< Weight of i1; i0 gets 1 - w1.
};

inline BilinearTap bilinearTap(int i, int n_pixels, int n_patches) {
  const double scale = static_cast<double>(n_patches) / n_pixels;
  double src = (i + 0.5) * scale - 0.5;
  if (src < 0.0) src = 0.0;
  BilinearTap tap;
  tap.i0 = static_cast<int>(src);
  if (tap.i0 > n_patches - 1) tap.i0 = n_patches - 1;
  tap.i1 = tap.i0 < n_patches - 1 ? tap.i0 + 1 : tap.i0;
  tap.w1 = static_cast<float>(src - tap.i0);
  if (tap.i1 == tap.i0) tap.w1 = 0.0f;
  return tap;
}

/// Blur half-width in cells: round-half-even(blur_radius_m / cell_size_m) as Python's round().
inline int blurHalfWidthCells(double blur_radius_m, double cell_size_m) {
  return static_cast<int>(std::nearbyint(blur_radius_m / cell_size_m));
}

/// Blur sigma in cells for a cell at range_m from the camera: range * depth_factor / cell, with a
/// floor of 1e-6 cells so the kernel is a delta (not 0/0) at the camera.
inline double blurSigmaCells(double range_m, double depth_factor, double cell_size_m) {
  const double s = range_m * depth_factor / cell_size_m;
  return s > 1e-6 ? s : 1e-6;
}

}  // namespace divnav
