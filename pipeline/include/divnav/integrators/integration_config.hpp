#pragma once
/// @file integration_config.hpp
/// Parameters of feature integration (OneMap projection, shared/docs/method.md section 3).

#include <string>

namespace divnav {

/// How the per-frame (cells x patches) weight matrix is multiplied with the (patches x f) patch
/// matrix.
enum class SparseBackend {
  kCsr,      ///< In-house CSR row kernel in float (default: fastest here, see docs/benchmarks.md).
  kCholmod,  ///< SuiteSparse CHOLMOD cholmod_sdmult (double precision).
};

struct IntegrationConfig {
  // Depth validity.
  double max_depth_m = 10.0;  ///< Readings beyond are dropped (no surface).

  // Pixel weights s = (1 - tanh(gradient_factor * g)) * exp(-((d_opt - d) / f_opt)^2 / 3).
  int pool_window_px = 11;          ///< Min-pool of depth and max-pool of its gradient.
  double gradient_factor = 0.2;     ///< Spot: 0.1.
  double optimal_distance_m = 1.0;  ///< d_opt. Spot: 2.0.
  double optimal_factor_m = 1.5;    ///< f_opt. Spot: 2.5.
  double min_pixel_weight = 1e-5;   ///< Pixels with s below are dropped.

  // Range-dependent Gaussian blur of the measurement: sigma_cells = range * depth_factor / cell.
  /// Kernel half-width in metres; half-width in cells = round-half-even(blur_radius_m / cell), so
  /// OneMap's released 0.05 m at 0.1 m cells rounds to 0 (blur off).
  double blur_radius_m = 0.2;
  double depth_factor = 0.01;
  /// Kernel taps whose normalised weight is below this are skipped (at 3 m and 0.1 m cells sigma is
  /// 0.3 cells, so taps 2 cells out weigh ~1e-10: pruning them keeps the operator 3x sparser).
  double blur_min_weight = 1e-6;

  // Obstacles: a point between these heights above the floor marks its cell.
  double floor_z_m = 0.0;  ///< Floor height in the world frame (z up).
  double obstacle_min_height_m = 0.28;
  double obstacle_max_height_m = 1.38;
  /// Points more than this below the floor are a hole (stairs, a drop): the ray's crossing of the
  /// floor plane is marked as an obstacle. <= 0 disables hole marking. 0.22 m is OneMap's
  /// simulation config (floor_threshold -1.1 m from a camera 0.88 m above the floor).
  double hole_depth_m = 0.22;

  SparseBackend backend = SparseBackend::kCsr;

  /// The paper's simulation setting (blur on, 0.2 m half-width).
  static IntegrationConfig simulation();
  /// OneMap's released simulation config: blur kernel rounds to 1x1, i.e. off.
  static IntegrationConfig oneMapReleased();
  /// Spot / RealSense D455 values. Holes at 0.1 m below the floor: OneMap's Spot config does not
  /// mark holes at all (filter_stairs false); kept on purpose as a safety margin
  /// (docs/conventions).
  static IntegrationConfig realRobot();
  std::string describe() const;
};

}  // namespace divnav
