#pragma once
/// @file consensus_filter.hpp
/// The consensus filter of the paper's "Navigation and Validation" section: a detection counts
/// only if the detector fired AND the detected object's cell is in the top `top_percent` percent
/// of S_comb over the observed cells (5 % in the paper; OneMap used 1 %).
///
/// Threshold definition: with n observed cells and k = max(1, ceil(n * top_percent / 100)), the
/// threshold is the k-th largest S_comb among them; a cell passes if it is observed and
/// S_comb >= threshold (ties at the threshold pass). No observed cell: nothing passes.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/grid_geometry.hpp"

namespace divnav::nav {

/// The top-percent threshold of s_comb over the cells with observed != 0. `scratch` is reused
/// (reserve it to the cell count to avoid allocation); the selection is std::nth_element.
/// nullopt if no cell is observed. kSizeMismatch if the sizes differ, kInvalidArgument if
/// top_percent is not in (0, 100], kNonFinite if an observed cell's S_comb is not finite.
Expected<std::optional<float>> topPercentThreshold(std::span<const float> s_comb,
                                                   std::span<const std::uint8_t> observed,
                                                   double top_percent, std::vector<float>& scratch);

/// The gate itself: detector fired, cell inside the grid and observed, S_comb at the cell >=
/// threshold (a missing threshold rejects). Pure; false on any out-of-range input.
bool passesConsensus(bool detector_fired, CellIndex cell, const GridGeometry& grid,
                     std::span<const float> s_comb, std::span<const std::uint8_t> observed,
                     std::optional<float> threshold) noexcept;

/// Convenience holder of the config and the reused buffer. NOT thread safe.
class ConsensusFilter {
 public:
  /// top_percent in (0, 100]; an invalid value falls back to 5.
  explicit ConsensusFilter(double top_percent = 5.0, std::size_t reserve_cells = 0);
  double topPercent() const noexcept { return top_percent_; }
  /// Recomputes the threshold from the current S_comb (call once per map update).
  Status update(std::span<const float> s_comb, std::span<const std::uint8_t> observed);
  std::optional<float> threshold() const noexcept { return threshold_; }
  bool accepts(bool detector_fired, CellIndex cell, const GridGeometry& grid,
               std::span<const float> s_comb,
               std::span<const std::uint8_t> observed) const noexcept {
    return passesConsensus(detector_fired, cell, grid, s_comb, observed, threshold_);
  }

 private:
  double top_percent_;
  std::optional<float> threshold_;
  std::vector<float> scratch_;
};

}  // namespace divnav::nav
