#pragma once
/// @file path.hpp
/// A grid path from the planner: cells from start to goal, 8-connected, and its cost.

#include <vector>

#include "divnav/map/grid_geometry.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {

struct Path {
  std::vector<CellIndex> cells;  ///< Start first, goal last; consecutive cells are 8-neighbours.
  double cost = 0.0;             ///< Sum of the step costs (metres x cost multipliers).
  double length_m = 0.0;         ///< Geometric length (metres).
  /// Empties the path, keeping its capacity.
  void clear() noexcept {
    cells.clear();
    cost = 0.0;
    length_m = 0.0;
  }
};

/// Writes the centres of the path's cells as world waypoints into `out` (cleared first; reuses its
/// capacity).
void pathToWaypoints(const GridGeometry& grid, const Path& path, std::vector<Waypoint>& out);

}  // namespace divnav::nav
