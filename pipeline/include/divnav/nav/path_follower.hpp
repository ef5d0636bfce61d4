#pragma once
/// @file path_follower.hpp
/// Follows a world path with a lookahead point and outputs either a discrete action (the
/// simulator's forward 0.25 m / turn 15 deg, or stop) or a unicycle velocity command with limits.
///
/// Each call first updates the progress index: the waypoint nearest to the agent among the next
/// progress_window waypoints (progress never goes back). The lookahead point is the first waypoint
/// after the progress index at least lookahead_m from the agent (the last waypoint if none).
/// The goal (last waypoint) is reached when the agent is within goal_tolerance_m of it.
/// Discrete: stop if reached; else turn toward the lookahead point while the heading error exceeds
/// half a turn step (turning reduces the error), else move forward.
/// Velocity: (0, 0) if reached; else omega = clamp(heading_gain * error, +-max_omega_rps), and
/// v = max_v_mps * max(0, cos(error)), zero when |error| > rotate_in_place_rad, and no faster than
/// distance_to_goal * approach_gain so the agent slows down at the end.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {

enum class FollowerAction : std::uint8_t { kForward, kTurnLeft, kTurnRight, kStop };

/// Name for logs ("forward", "turn_left", ...).
const char* followerActionName(FollowerAction action) noexcept;

struct VelocityCommand {
  double v_mps = 0.0;      ///< Forward speed.
  double omega_rps = 0.0;  ///< Turn rate, positive = counter-clockwise (left).
};

struct FollowerConfig {
  double lookahead_m = 0.5;
  double goal_tolerance_m = 0.5;  ///< Reached-goal radius.
  double turn_step_deg = 15.0;    ///< The discrete turn action.
  double max_v_mps = 0.5;
  double max_omega_rps = 1.0;
  double heading_gain = 1.5;         ///< omega per radian of heading error.
  double rotate_in_place_rad = 1.0;  ///< Above this heading error, v = 0.
  double approach_gain = 1.0;        ///< v <= approach_gain * distance to the goal (1/s).
  int progress_window = 40;          ///< Waypoints searched ahead of the progress index.
  int max_waypoints = 4096;          ///< Capacity reserved at construction.

  Status validate() const;
  std::string describe() const;
};

/// NOT thread safe. Holds a copy of the path in a buffer reserved at construction.
class PathFollower {
 public:
  /// The default config; setConfig() sets another (a bad one is an error, never replaced).
  PathFollower();
  /// kInvalidArgument (and no change) for a config that fails validate().
  Status setConfig(const FollowerConfig& config);
  const FollowerConfig& config() const noexcept { return config_; }

  /// Replaces the path (start first) and resets the progress. kInvalidArgument if empty, longer
  /// than max_waypoints or not finite (the previous path stays).
  Status setPath(std::span<const Waypoint> waypoints);
  void clearPath() noexcept;
  bool hasPath() const noexcept { return !path_.empty(); }
  std::size_t progressIndex() const noexcept { return progress_; }

  /// kInvalidArgument if the pose is not finite, kUnavailable without a path (state unchanged).
  Expected<FollowerAction> nextAction(const Pose2D& pose) noexcept;
  Expected<VelocityCommand> nextVelocity(const Pose2D& pose) noexcept;
  /// The current lookahead point (after updating the progress for `pose`).
  Expected<Waypoint> lookahead(const Pose2D& pose) noexcept;
  /// True if the pose is within goal_tolerance_m of the last waypoint (false without a path).
  bool goalReached(const Pose2D& pose) const noexcept;

 private:
  Status prepare(const Pose2D& pose) noexcept;
  Waypoint lookaheadPoint(const Pose2D& pose) const noexcept;

  FollowerConfig config_;
  std::vector<Waypoint> path_;
  std::size_t progress_ = 0;
};

}  // namespace divnav::nav
