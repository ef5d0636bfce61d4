#pragma once
/// @file plan_error.hpp
/// Planner outcomes, following nav2's planner error taxonomy (house style section 3).

namespace divnav::nav {

enum class PlanError {
  kNone = 0,          ///< A path was found.
  kNoMap,             ///< plan() before a successful setMap().
  kStartOutOfBounds,  ///< The start cell is outside the grid (or the start point is not finite).
  kGoalOutOfBounds,   ///< The goal cell is outside the grid (or the goal point is not finite).
  kStartOccupied,     ///< No navigable cell within the snap radius of the start.
  kGoalOccupied,      ///< No navigable cell within the snap radius of the goal.
  kNoPath,            ///< Start and goal are navigable but not connected through N.
  kTimeout,           ///< The expansion limit of PlannerConfig was reached first.
};

/// Name for logs ("start_occupied").
const char* planErrorName(PlanError error) noexcept;

}  // namespace divnav::nav
