#pragma once
/// @file frontier_extractor.hpp
/// Frontier candidates (shared/docs/method.md section 8, OneMap style): the boundary between the
/// semantically explored map E and the observed-but-not-explored cells O - E. See
/// docs/navigation.md for the exact definition implemented here:
///  1. E' = E with every 4-connected pocket of non-E cells that does not touch the map border and
///     covers less than min_pocket_area_m2 filled in (pockets are ignored).
///  2. R = the largest 8-connected region of E'.
///  3. A frontier cell is a cell of R with a 4-neighbour in O - E' whose whole 3x3 neighbourhood
///     is navigable (cells outside the grid count as not navigable).
///  4. Frontier cells are split into 8-connected segments; segments with fewer than
///     min_segment_cells cells are dropped.
///  5. The goal of a segment is the cell at half the arc length of the segment's longest geodesic
///     path (double BFS inside the segment; steps 1 or sqrt(2) cells).
///  6. Score = score_offset + max S_comb over the cells of O - E' reached by a BFS from the goal
///     cell of at most round(bfs_radius_m / cell) 8-connected steps. The BFS expands only through
///     navigable cells, but a non-navigable O - E' cell next to an expanded cell is counted
///     (objects are obstacles too).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/map/grid_geometry.hpp"
#include "divnav/nav/nav_candidate.hpp"

namespace divnav::nav {

struct FrontierConfig {
  double bfs_radius_m = 2.5;        ///< Scoring reach: 25 BFS steps at 0.1 m.
  double min_pocket_area_m2 = 1.0;  ///< Enclosed non-E pockets smaller than this are filled.
  int min_segment_cells = 2;        ///< Smaller frontier segments are dropped.
  float score_offset = 1.0f;        ///< Added to S_comb (scores used for goals are S + 1).

  /// kInvalidArgument if a value is non-finite or out of range.
  Status validate() const;
  std::string describe() const;
};

/// Counters of the last extract() (for logs and tests).
struct FrontierStats {
  std::int64_t pockets_filled = 0;  ///< Pockets of non-E cells filled into E'.
  std::int64_t pocket_cells_filled = 0;
  std::int64_t largest_region_cells = 0;
  std::int64_t frontier_cells = 0;  ///< Before the segment size filter.
  std::int64_t segments = 0;        ///< Segments kept.
};

/// NOT thread safe (reuses internal buffers). Buffers are sized on the first call for a grid size
/// and reused after: no allocation in steady state apart from growth of the output vector.
class FrontierExtractor {
 public:
  /// The default config; setConfig() sets another (a bad one is an error, never replaced).
  FrontierExtractor();
  /// kInvalidArgument if the config is invalid; the previous one stays.
  Status setConfig(const FrontierConfig& config);
  const FrontierConfig& config() const noexcept { return config_; }

  /// Extracts the frontier candidates into `out` (cleared first), one per segment, in the order of
  /// the segments' first cell (row-major). Layers and s_comb are dense over `grid` (linear index
  /// iy * size_x + ix). kSizeMismatch if any size disagrees with the grid, kNonFinite if s_comb has
  /// a non-finite value; `out` is then empty.
  Status extract(const GridGeometry& grid, const ExplorationLayers& layers,
                 std::span<const float> s_comb, std::vector<NavCandidate>& out);

  const FrontierStats& lastStats() const noexcept { return stats_; }
  /// 1 for the frontier cells of the last extract() (before the segment filter), dense.
  const std::vector<std::uint8_t>& frontierMask() const noexcept { return frontier_; }
  /// E' of the last extract(): E with the small pockets filled, dense.
  const std::vector<std::uint8_t>& filledExplored() const noexcept { return explored_; }

 private:
  void resize(std::size_t cells);
  std::uint32_t nextStamp();

  FrontierConfig config_;
  FrontierStats stats_;
  std::vector<std::uint8_t> explored_;  ///< E'.
  std::vector<std::uint8_t> frontier_;
  std::vector<std::int32_t> label_;
  std::vector<std::int32_t> queue_;
  std::vector<std::int32_t> segment_;  ///< Cells of the current segment.
  std::vector<std::int32_t> parent_;
  std::vector<std::int32_t> depth_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t stamp_value_ = 0;
};

}  // namespace divnav::nav
