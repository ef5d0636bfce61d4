#pragma once
/// @file exploration_layers.hpp
/// The four binary maps of the paper's "Navigation and Validation" section, dense over the grid:
/// O observed (c > 0), E semantically explored (1/c < 0.2), C searched for the current query
/// (1/c_chk < 0.2), N navigable (not occupied after dilation by the agent radius; unknown counts
/// as navigable). Values 0/1, linear cell index.

#include <cstdint>
#include <vector>

#include "divnav/integrators/sliding_window_extremum.hpp"
#include "divnav/map/belief_map.hpp"

namespace divnav {

struct ExplorationLayers {
  int size_x = 0;
  int size_y = 0;
  std::vector<std::uint8_t> observed;
  std::vector<std::uint8_t> explored;
  std::vector<std::uint8_t> checked;
  std::vector<std::uint8_t> occupied;  ///< O > occupied_threshold, before dilation.
  std::vector<std::uint8_t> navigable;
};

/// Side of the square dilation kernel for the agent radius, as OneMap: int(radius / cell) rounded
/// up to odd (0.2 m at 0.1 m -> 3 cells).
int navigableKernelCells(double agent_radius_m, double cell_size_m);

/// Working memory of computeExplorationLayers (the dilation), kept by the caller to reuse.
struct ExplorationScratch {
  std::vector<float> occupied;
  std::vector<float> dilated;
  SlidingWindowScratch window;
};

/// Recomputes all layers from the map. Sizes the vectors on first use, reuses them after: with a
/// kept scratch, no allocation in steady state.
void computeExplorationLayers(const BeliefMap& map, ExplorationLayers& out,
                              ExplorationScratch& scratch);
/// Same with a temporary scratch (allocates; for one-off use).
void computeExplorationLayers(const BeliefMap& map, ExplorationLayers& out);

}  // namespace divnav
