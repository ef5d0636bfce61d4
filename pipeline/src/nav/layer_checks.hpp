#pragma once
// Private to divnav_nav: input checks shared by the extractors and the planner.

#include <cmath>
#include <span>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/map/grid_geometry.hpp"

namespace divnav::nav::detail {

inline Status checkGrid(const GridGeometry& grid) {
  if (grid.size_x <= 0 || grid.size_y <= 0 || !(grid.cell_size_m > 0.0) ||
      !std::isfinite(grid.cell_size_m)) {
    return {ErrorCode::kInvalidArgument, "grid must have positive sizes and a positive cell size"};
  }
  return Status::ok();
}

inline Status checkLayer(std::size_t size, std::size_t cells, const char* name) {
  if (size != cells) {
    return {ErrorCode::kSizeMismatch, std::string(name) + " has " + std::to_string(size) +
                                          " cells but the grid has " + std::to_string(cells) +
                                          " (compute the layers for this grid)"};
  }
  return Status::ok();
}

/// Checks the layers the extractors read and s_comb against the grid.
inline Status checkInputs(const GridGeometry& grid, const ExplorationLayers& layers,
                          std::span<const float> s_comb) {
  if (Status s = checkGrid(grid); !s) return s;
  if (layers.size_x != grid.size_x || layers.size_y != grid.size_y) {
    return {ErrorCode::kSizeMismatch, "exploration layers are " + std::to_string(layers.size_x) +
                                          "x" + std::to_string(layers.size_y) +
                                          " but the grid is " + std::to_string(grid.size_x) + "x" +
                                          std::to_string(grid.size_y)};
  }
  const auto cells = static_cast<std::size_t>(grid.cellCount());
  for (auto [size, name] :
       {std::pair{layers.observed.size(), "observed"},
        std::pair{layers.explored.size(), "explored"}, std::pair{layers.checked.size(), "checked"},
        std::pair{layers.navigable.size(), "navigable"}, std::pair{s_comb.size(), "s_comb"}}) {
    if (Status s = checkLayer(size, cells, name); !s) return s;
  }
  for (float v : s_comb) {
    if (!std::isfinite(v)) return {ErrorCode::kNonFinite, "s_comb has a non-finite value"};
  }
  return Status::ok();
}

}  // namespace divnav::nav::detail
