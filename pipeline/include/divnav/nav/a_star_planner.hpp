#pragma once
/// @file a_star_planner.hpp
/// Admissible 8-connected A* on the navigable map N with an obstacle-proximity cost.
///
/// Step cost from cell a to its 8-neighbour b: len(a, b) * cell_size_m * m(b), len = 1 or sqrt(2),
/// m(b) = 1 + obstacle_cost_weight * max(0, 1 - d(b) / obstacle_influence_m), d(b) the exact
/// Euclidean distance (metres, cell centre to cell centre) from b to the nearest occupied cell.
/// Since m >= 1, the octile distance x cell_size_m never overestimates: the heuristic is admissible
/// and consistent, so the first expansion of the goal is optimal. Diagonal steps need both
/// orthogonal neighbours navigable (no corner cutting) unless allow_corner_cutting.
/// Start and goal are snapped to the nearest navigable cell within snap_radius_m.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/grid_geometry.hpp"
#include "divnav/nav/path.hpp"
#include "divnav/nav/plan_error.hpp"

namespace divnav::nav {

struct PlannerConfig {
  double obstacle_influence_m = 0.6;  ///< Beyond this distance from an obstacle, no extra cost.
  double obstacle_cost_weight = 3.0;  ///< m = 1 + weight right next to an obstacle.
  double snap_radius_m = 0.5;         ///< Start/goal snapping radius (0: no snapping).
  bool allow_corner_cutting = false;
  std::int64_t max_expansions = 0;  ///< 0: unlimited; otherwise kTimeout after this many.

  Status validate() const;
  std::string describe() const;
};

/// The outcome of one plan() call (nav2-style error plus what the planner did). Cheap to copy.
struct [[nodiscard]] PlanResult {
  PlanError error = PlanError::kNoMap;
  CellIndex start;              ///< The start cell after snapping.
  CellIndex goal;               ///< The goal cell after snapping.
  double cost = 0.0;            ///< Path cost (when ok()).
  std::int64_t expansions = 0;  ///< Cells expanded.
  /// planTowards() only: the goal was unreachable and the path ends at the reachable cell
  /// nearest to it (`goal` is that cell).
  bool partial = false;
  bool ok() const noexcept { return error == PlanError::kNone; }
  explicit operator bool() const noexcept { return ok(); }
  /// The error as a Status (kOk when ok()).
  Status status() const;
};

/// NOT thread safe. All search buffers are sized by setMap() for the grid and reused by plan():
/// replanning on the same grid size allocates nothing (the output path grows only if it is longer
/// than its capacity; reserve it to avoid even that).
class AStarPlanner {
 public:
  /// The default config; setConfig() sets another (a bad one is an error, never replaced).
  AStarPlanner();
  Status setConfig(const PlannerConfig& config);  ///< Takes effect at the next setMap().
  const PlannerConfig& config() const noexcept { return config_; }

  /// Copies N and computes the cost multipliers from the occupied layer (before dilation, so the
  /// proximity cost sees the real obstacles). Both dense over `grid` (linear index). kSizeMismatch
  /// / kInvalidArgument on bad input; the previous map then stays.
  Status setMap(const GridGeometry& grid, std::span<const std::uint8_t> navigable,
                std::span<const std::uint8_t> occupied);
  bool hasMap() const noexcept { return has_map_; }
  const GridGeometry& grid() const noexcept { return grid_; }

  /// Plans from start to goal (cells). `out` is cleared, then filled when ok().
  PlanResult plan(CellIndex start, CellIndex goal, Path& out) noexcept;
  /// Same with world points (kStartOutOfBounds / kGoalOutOfBounds if outside or not finite).
  PlanResult planWorld(double start_x_m, double start_y_m, double goal_x_m, double goal_y_m,
                       Path& out) noexcept;

  /// Like plan(), but when the goal has no navigable cell within the snap radius or is not
  /// connected to the start (kGoalOccupied / kNoPath), plans instead to the cell of the start's
  /// connected component nearest to the goal (Euclidean; ties to the cheaper path, then the lower
  /// linear index) and sets PlanResult::partial. Used to approach an object seen across space
  /// not yet mapped as navigable. Costs one Dijkstra over the component in that case.
  PlanResult planTowards(CellIndex start, CellIndex goal, Path& out) noexcept;
  PlanResult planWorldTowards(double start_x_m, double start_y_m, double goal_x_m, double goal_y_m,
                              Path& out) noexcept;
  /// m(cell) of the current map (linear index; 0 <= linear < cellCount()).
  float costMultiplier(std::int32_t linear) const noexcept { return multiplier_[linear]; }
  /// Distance (metres) to the nearest occupied cell; +inf on a grid without obstacles.
  float obstacleDistanceM(std::int32_t linear) const noexcept { return distance_m_[linear]; }
  bool navigable(std::int32_t linear) const noexcept { return navigable_[linear] != 0; }
  /// Bytes held by the planner's buffers (for the no-growth test and logs).
  std::size_t bufferBytes() const noexcept;

 private:
  bool snap(CellIndex& c) const noexcept;
  /// One search from s: A* (use_heuristic, towards `goal`) or Dijkstra; stops when t (-1: never)
  /// is expanded. Leaves g_/parent_/closed_ stamped with search_. True if t was expanded.
  bool search(std::int32_t s, std::int32_t t, CellIndex goal, bool use_heuristic,
              PlanResult& r) noexcept;
  void extractPath(std::int32_t t, PlanResult& r, Path& out) const;
  void heapPush(std::int32_t cell, double f) noexcept;
  void heapDecrease(std::int32_t cell, double f) noexcept;
  std::int32_t heapPop() noexcept;
  void siftUp(std::size_t pos) noexcept;
  void siftDown(std::size_t pos) noexcept;

  PlannerConfig config_;
  GridGeometry grid_;
  bool has_map_ = false;
  std::vector<std::uint8_t> navigable_;
  std::vector<float> distance_m_;
  std::vector<float> multiplier_;
  std::vector<double> edt_f_;  ///< Scratch of the distance transform (one row or column).
  std::vector<double> edt_z_;
  std::vector<int> edt_v_;
  std::vector<double> edt_d_;
  std::vector<double> edt_sq_;  ///< Squared distances in cells, whole grid.
  // Search state, stamped so a plan does not clear whole arrays.
  std::vector<double> g_;
  std::vector<double> f_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint32_t> seen_;    ///< == search_ if g_/parent_ are valid for this search.
  std::vector<std::uint32_t> closed_;  ///< == search_ once expanded.
  std::vector<std::int32_t> heap_;     ///< Indexed binary min-heap on f_.
  std::vector<std::int32_t> heap_pos_;
  std::size_t heap_size_ = 0;
  std::uint32_t search_ = 0;
};

}  // namespace divnav::nav
