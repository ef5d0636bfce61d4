#pragma once
/// @file map_config.hpp
/// Configuration of the semantic belief map: grid, storage and the uncertainty-update thresholds.
/// Defaults are the simulation values of shared/docs/method.md (OneMap's mapping_conf_sim.yaml).

#include <string>

#include "divnav/core/status.hpp"
#include "divnav/map/grid_geometry.hpp"

namespace divnav {

enum class FeatureStorage {
  kFloat32,  ///< 4 bytes per feature value.
  kFloat16,  ///< 2 bytes per feature value (IEEE half, round to nearest even); math stays float32.
};

struct BeliefMapConfig {
  GridGeometry grid;         ///< 600 x 600 cells at 0.1 m (simulation).
  int feature_dim = 768;     ///< f: must match the patch encoder.
  int tile_size_cells = 16;  ///< Tiles of tile x tile cells are allocated on first touch.
  FeatureStorage storage = FeatureStorage::kFloat32;

  double occupied_threshold = 0.4;  ///< Cell occupied if obstacle value O > this (Spot: 0.5).
  double explored_variance = 0.2;   ///< E: 1 / c < this.
  double checked_variance = 0.2;    ///< C: 1 / c_chk < this.
  double agent_radius_m = 0.2;      ///< Dilation of occupied cells for N (Spot: 0.32).

  /// Simulation preset: 600 x 600 @ 0.1 m.
  static BeliefMapConfig simulation();
  /// Real-robot preset (Spot): 300 x 300 @ 0.2 m, occupied 0.5, radius 0.32 m.
  static BeliefMapConfig realRobot();
  /// Tiles per row and per column of the map's tile grid (edge tiles may stick out of the grid);
  /// tile index = tile_y * tilesX() + tile_x. For a valid config (validate()).
  int tilesX() const noexcept { return (grid.size_x + tile_size_cells - 1) / tile_size_cells; }
  int tilesY() const noexcept { return (grid.size_y + tile_size_cells - 1) / tile_size_cells; }
  /// One line for logs.
  std::string describe() const;
  /// kInvalidArgument on a non-positive or too large grid (> 2^30 cells), cell size, feature dim,
  /// or a tile size outside [1, 256].
  Status validate() const;
};

}  // namespace divnav
