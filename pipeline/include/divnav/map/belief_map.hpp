#pragma once
/// @file belief_map.hpp
/// The semantic belief map (OneMap's map, shared/docs/method.md section 4): per cell a mean feature
/// F, its precision c, a checked precision c_chk and an obstacle value O, fused with an information
/// filter.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/cell_measurements.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/map/map_tile.hpp"

namespace divnav {

/// Counts of cells per binary layer (for logs and summary.json).
struct MapCounts {
  std::int64_t observed = 0;
  std::int64_t explored = 0;
  std::int64_t checked = 0;
  std::int64_t occupied = 0;
  std::int64_t allocated_tiles = 0;
};

/// NOT thread safe: one owner (the update stage) mutates it; readers get copies of tiles.
class BeliefMap {
 public:
  /// Fails (kInvalidArgument) on a non-positive size, cell size, feature dim or tile size.
  static Expected<BeliefMap> create(const BeliefMapConfig& config);

  const BeliefMapConfig& config() const noexcept { return config_; }
  const GridGeometry& grid() const noexcept { return config_.grid; }
  int featureDim() const noexcept { return config_.feature_dim; }

  /// Fuses one frame's measurements (information filter, per touched cell):
  ///   F <- (c F + c_new F_new) / (c + c_new);  c <- c + c_new;  c_chk <- c_chk + c_new;
  ///   O <- (c O + w o_new) / (c + w) with c before this frame and w = obstacle_weight.
  /// Rejects the whole frame (map unchanged) on a wrong feature dim, array sizes that disagree, a
  /// cell index outside the grid or repeated, or any non-finite / negative value.
  Status integrate(const CellMeasurements& m);

  /// The first frame's footprint bonus, as OneMap (navigator add_data): adds `bonus` to the
  /// precision AND the checked precision of the cells [px - h, px + h) x [py - h, py + h), with
  /// h = round(half_size_m / cell) and (px, py) the robot's cell as OneMap's metric_to_px gives it
  /// (floor(x / cell + n / 2 + 1e-9)): the robot's own 2 x 2 m counts as seen and as searched
  /// (+10 on 20 x 20 cells at 0.1 m). Cells outside the grid are skipped.
  Status addFootprintBonus(double x_m, double y_m, double half_size_m, float bonus);

  /// c_chk <- 0 everywhere (a new query starts; the searched map C becomes empty).
  void resetChecked();

  // --- reads -------------------------------------------------------------------------------
  /// Monotonic counter, incremented by every accepted change.
  std::uint64_t generation() const noexcept { return generation_; }
  int tilesX() const noexcept { return tiles_x_; }
  int tilesY() const noexcept { return tiles_y_; }
  /// The tile (nullptr if never touched).
  const MapTile* tile(int tile_x, int tile_y) const noexcept;
  const MapTile* tileByIndex(int tile_index) const noexcept { return tiles_[tile_index].get(); }
  /// Indices (tile_y * tilesX() + tile_x) of allocated tiles, in allocation order.
  const std::vector<int>& allocatedTiles() const noexcept { return allocated_; }

  float precision(CellIndex c) const noexcept;
  float checkedPrecision(CellIndex c) const noexcept;
  float obstacle(CellIndex c) const noexcept;
  /// Copies cell c's feature into out (size featureDim()); zeros if never touched.
  void feature(CellIndex c, std::span<float> out) const noexcept;

  /// Dense copies of scalar layers over the whole grid (size grid().cellCount(), linear index).
  void densePrecision(std::vector<float>& out) const;
  void denseCheckedPrecision(std::vector<float>& out) const;
  void denseObstacle(std::vector<float>& out) const;

  MapCounts counts() const;
  /// Bytes held by the map's tiles (features + scalar layers + bookkeeping).
  std::size_t memoryBytes() const noexcept;

  // --- layer predicates (OneMap's exact comparisons) ------------------------------------
  bool isObserved(float c) const noexcept { return c > 0.0f; }
  bool isExplored(float c) const noexcept {
    return 1.0f / (c + 1e-8f) < static_cast<float>(config_.explored_variance);
  }
  bool isChecked(float c_chk) const noexcept {
    return 1.0f / (c_chk + 1e-8f) < static_cast<float>(config_.checked_variance);
  }
  bool isOccupied(float o) const noexcept {
    return o > static_cast<float>(config_.occupied_threshold);
  }

  /// Replaces a tile wholesale (replicas in the query stage, checkpoint loading). The tile's
  /// arrays must have this map's sizes; kSizeMismatch otherwise (map unchanged).
  Status putTile(const MapTile& tile);

  /// Sets the generation counter after loading a checkpoint (never lowers it).
  void restoreGeneration(std::uint64_t generation) noexcept {
    if (generation > generation_) generation_ = generation;
  }

 private:
  explicit BeliefMap(const BeliefMapConfig& config);
  MapTile& ensureTile(int tile_x, int tile_y);
  int cellsPerTile() const noexcept { return config_.tile_size_cells * config_.tile_size_cells; }

  BeliefMapConfig config_;
  int tiles_x_ = 0;
  int tiles_y_ = 0;
  std::vector<std::unique_ptr<MapTile>> tiles_;
  std::vector<int> allocated_;
  std::uint64_t generation_ = 0;
  std::vector<float> scratch_;           ///< One feature vector (float16 path).
  std::vector<std::uint8_t> cell_mark_;  ///< Grid-sized, all 0 between calls.
};

}  // namespace divnav
