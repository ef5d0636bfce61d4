#pragma once
/// @file path_follower.hpp
/// A pure-pursuit path follower: the base pose and a planned path (world frame,
/// docs/conventions.md) in, a velocity command in the base frame (x forward, y left, yaw about +z)
/// out. No DDS, no state: one call per command.
///
/// The target is the point `lookahead_m` along the path (by arc length) from the path point
/// closest to the base, or the path's last point if the path ends sooner. Speed is max_linear_mps,
/// scaled down by (distance to goal / lookahead_m) within one lookahead of the goal.
///  - differential: if the target's bearing is beyond rotate_in_place_rad, turn in place
///    (wz = heading_gain * bearing, clamped); else follow the arc through the target
///    (curvature 2 y / d^2); if that arc needs more than max_angular_radps, vx and wz are
///    scaled down together (same arc). Never drives backwards.
///  - holonomic: translate straight towards the target (vx, vy), both scaled together so that
///    |vx| <= max_linear_mps and |vy| <= max_lateral_mps; wz = heading_gain * bearing (clamped),
///    so the base turns to face where it goes.
/// Zero command when the path is empty, the goal (last point) is within goal_tolerance_m, or the
/// pose or a waypoint is not finite.
///
/// Not nav::PathFollower: that one steps the simulated agent (discrete forward / turn actions,
/// a progress index that never goes back), and the evaluation's figures rest on it unchanged.
/// This one is the velocity command of a real base (ros2_out's cmd_vel), differential or
/// holonomic. Merging the two is left for when the simulator gets a continuous base.

#include <cstdint>
#include <span>

#include "divnav/core/status.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::robot_io {

enum class BaseKind : std::uint8_t { kDifferential, kHolonomic };

/// "differential", "holonomic".
const char* baseKindName(BaseKind kind) noexcept;

struct PathFollowerConfig {
  BaseKind base = BaseKind::kDifferential;
  double max_linear_mps = 0.5;
  double max_angular_radps = 1.0;
  double max_lateral_mps = 0.3;  ///< holonomic only
  double lookahead_m = 0.6;
  double goal_tolerance_m = 0.2;
  double heading_gain = 1.5;               ///< rad/s per rad of bearing
  double rotate_in_place_rad = 0.7853981;  ///< differential only (pi/4)

  /// Limits and lookahead finite and > 0, tolerance and gain finite and >= 0,
  /// rotate_in_place_rad in (0, pi]. kInvalidArgument naming the field.
  Status validate() const;
};

enum class FollowState : std::uint8_t {
  kFollowing,
  kTurningInPlace,
  kGoalReached,
  kNoPath,
  kInvalidInput,  ///< a non-finite pose or waypoint
};

/// "following", "turning_in_place", "goal_reached", "no_path", "invalid_input".
const char* followStateName(FollowState state) noexcept;

struct VelocityCommand {
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double wz_radps = 0.0;
  FollowState state = FollowState::kNoPath;
};

/// The command for `base` on `path` (start first). `config` must have passed validate().
/// Thread safe; no allocation.
VelocityCommand followPath(const PathFollowerConfig& config, const nav::Pose2D& base,
                           std::span<const nav::Waypoint> path) noexcept;

}  // namespace divnav::robot_io
