#pragma once
/// @file cluster_extractor.hpp
/// Cluster candidates (shared/docs/method.md section 8, OneMap style): high-S_comb regions inside
/// E - C (explored, not yet searched for this query). Exactly (docs/navigation.md):
///  1. D = E - C. S is min-max normalised over the cells of D: n = (S - min) / (max - min); no
///     clusters if D is empty or max - min < 1e-6.
///  2. Local maxima: cells p of D with n(p) > 0 and n(p) >= n(q) for every q of D in the square
///     window of 2h+1 cells around p, h = round(window_m / cell) / 2 (h = 5 at 1 m, 0.1 m).
///  3. In decreasing n order, each maximum not already inside a region grows one: 8-connected
///     flood over unassigned cells of D with n >= grow_ratio * n(p).
///  4. Regions of fewer than min_cluster_cells cells are dropped. The centre is the mean of the
///     region's cell centres; it is kept if its cell is not in C and lies in E or within
///     max_explored_distance_m of an E cell.
///  5. Score = score_offset + the peak (raw) S_comb of the region. The goal is the centre.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/map/grid_geometry.hpp"
#include "divnav/nav/nav_candidate.hpp"

namespace divnav::nav {

struct ClusterConfig {
  double window_m = 1.0;                 ///< Local-maximum window edge.
  float grow_ratio = 0.8f;               ///< Region growing down to this fraction of the maximum.
  int min_cluster_cells = 2;             ///< Smaller regions are dropped.
  double max_explored_distance_m = 1.5;  ///< Centre must be within this of an E cell.
  float score_offset = 1.0f;             ///< Added to S_comb.

  Status validate() const;
  std::string describe() const;
};

struct ClusterStats {
  std::int64_t domain_cells = 0;  ///< |E - C|.
  std::int64_t local_maxima = 0;
  std::int64_t regions = 0;   ///< Grown regions (before the filters).
  std::int64_t clusters = 0;  ///< Kept.
};

/// NOT thread safe (reuses internal buffers, sized on the first call for a grid size).
class ClusterExtractor {
 public:
  /// The default config; setConfig() sets another (a bad one is an error, never replaced).
  ClusterExtractor();
  Status setConfig(const ClusterConfig& config);
  const ClusterConfig& config() const noexcept { return config_; }

  /// Extracts the cluster candidates into `out` (cleared first), in decreasing order of their
  /// maximum's normalised value. Same size / finiteness checks as FrontierExtractor::extract.
  Status extract(const GridGeometry& grid, const ExplorationLayers& layers,
                 std::span<const float> s_comb, std::vector<NavCandidate>& out);

  const ClusterStats& lastStats() const noexcept { return stats_; }
  /// Region id (1-based, in extraction order of all grown regions) per cell of the last call, 0
  /// outside every region.
  const std::vector<std::int32_t>& regionLabels() const noexcept { return region_; }

 private:
  void resize(std::size_t cells);

  ClusterConfig config_;
  ClusterStats stats_;
  std::vector<float> norm_;  ///< n, -1 outside D.
  std::vector<float> row_max_;
  std::vector<float> win_max_;
  std::vector<std::int32_t> maxima_;
  std::vector<std::int32_t> region_;
  std::vector<std::int32_t> queue_;
};

}  // namespace divnav::nav
