#include "divnav/nav/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace divnav::nav {

const char* followerActionName(FollowerAction action) noexcept {
  switch (action) {
    case FollowerAction::kForward:
      return "forward";
    case FollowerAction::kTurnLeft:
      return "turn_left";
    case FollowerAction::kTurnRight:
      return "turn_right";
    case FollowerAction::kStop:
      return "stop";
  }
  return "unknown";
}

Status FollowerConfig::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!std::isfinite(lookahead_m) || lookahead_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "follower lookahead_m must be finite and >= 0"};
  }
  if (!std::isfinite(goal_tolerance_m) || goal_tolerance_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "follower goal_tolerance_m must be finite and >= 0"};
  }
  if (!positive(turn_step_deg) || !positive(max_v_mps) || !positive(max_omega_rps) ||
      !positive(heading_gain) || !positive(rotate_in_place_rad) || !positive(approach_gain)) {
    return {ErrorCode::kInvalidArgument,
            "follower turn step, speed limits and gains must be finite and > 0"};
  }
  if (progress_window < 1 || max_waypoints < 1) {
    return {ErrorCode::kInvalidArgument, "follower progress_window and max_waypoints must be >= 1"};
  }
  return Status::ok();
}

std::string FollowerConfig::describe() const {
  std::ostringstream s;
  s << "follower: lookahead " << lookahead_m << " m, goal tolerance " << goal_tolerance_m
    << " m, turn step " << turn_step_deg << " deg, v <= " << max_v_mps
    << " m/s, omega <= " << max_omega_rps << " rad/s";
  return s.str();
}

PathFollower::PathFollower() { path_.reserve(static_cast<std::size_t>(config_.max_waypoints)); }

Status PathFollower::setConfig(const FollowerConfig& config) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  path_.reserve(static_cast<std::size_t>(config_.max_waypoints));
  return Status::ok();
}

Status PathFollower::setPath(std::span<const Waypoint> waypoints) {
  if (waypoints.empty()) return {ErrorCode::kInvalidArgument, "path is empty"};
  if (waypoints.size() > static_cast<std::size_t>(config_.max_waypoints)) {
    return {ErrorCode::kInvalidArgument, "path has " + std::to_string(waypoints.size()) +
                                             " waypoints, more than max_waypoints " +
                                             std::to_string(config_.max_waypoints)};
  }
  for (const Waypoint& w : waypoints) {
    if (!std::isfinite(w.x_m) || !std::isfinite(w.y_m)) {
      return {ErrorCode::kNonFinite, "path has a non-finite waypoint"};
    }
  }
  path_.assign(waypoints.begin(), waypoints.end());
  progress_ = 0;
  return Status::ok();
}

void PathFollower::clearPath() noexcept {
  path_.clear();
  progress_ = 0;
}

bool PathFollower::goalReached(const Pose2D& pose) const noexcept {
  if (path_.empty() || !pose.isFinite()) return false;
  const Waypoint& g = path_.back();
  return distanceM(pose.x_m, pose.y_m, g.x_m, g.y_m) <= config_.goal_tolerance_m;
}

Status PathFollower::prepare(const Pose2D& pose) noexcept {
  if (!pose.isFinite()) return {ErrorCode::kInvalidArgument, "pose is not finite"};
  if (path_.empty()) return {ErrorCode::kUnavailable, "no path: call setPath() first"};
  const std::size_t end =
      std::min(path_.size(), progress_ + static_cast<std::size_t>(config_.progress_window) + 1);
  double best = distanceM(pose.x_m, pose.y_m, path_[progress_].x_m, path_[progress_].y_m);
  for (std::size_t k = progress_ + 1; k < end; ++k) {
    const double d = distanceM(pose.x_m, pose.y_m, path_[k].x_m, path_[k].y_m);
    if (d < best) {
      best = d;
      progress_ = k;
    }
  }
  return Status::ok();
}

Waypoint PathFollower::lookaheadPoint(const Pose2D& pose) const noexcept {
  for (std::size_t k = progress_; k < path_.size(); ++k) {
    if (distanceM(pose.x_m, pose.y_m, path_[k].x_m, path_[k].y_m) >= config_.lookahead_m) {
      return path_[k];
    }
  }
  return path_.back();
}

Expected<Waypoint> PathFollower::lookahead(const Pose2D& pose) noexcept {
  if (Status s = prepare(pose); !s) return s;
  return lookaheadPoint(pose);
}

Expected<FollowerAction> PathFollower::nextAction(const Pose2D& pose) noexcept {
  if (Status s = prepare(pose); !s) return s;
  if (goalReached(pose)) return FollowerAction::kStop;
  const Waypoint target = lookaheadPoint(pose);
  const double heading = std::atan2(target.y_m - pose.y_m, target.x_m - pose.x_m);
  const double error = wrapAngleRad(heading - pose.yaw_rad);
  const double half_turn = 0.5 * config_.turn_step_deg * std::numbers::pi / 180.0;
  if (error > half_turn) return FollowerAction::kTurnLeft;
  if (error < -half_turn) return FollowerAction::kTurnRight;
  return FollowerAction::kForward;
}

Expected<VelocityCommand> PathFollower::nextVelocity(const Pose2D& pose) noexcept {
  if (Status s = prepare(pose); !s) return s;
  if (goalReached(pose)) return VelocityCommand{};
  const Waypoint target = lookaheadPoint(pose);
  const double heading = std::atan2(target.y_m - pose.y_m, target.x_m - pose.x_m);
  const double error = wrapAngleRad(heading - pose.yaw_rad);
  VelocityCommand cmd;
  cmd.omega_rps =
      std::clamp(config_.heading_gain * error, -config_.max_omega_rps, config_.max_omega_rps);
  if (std::abs(error) <= config_.rotate_in_place_rad) {
    const Waypoint& g = path_.back();
    const double to_goal = distanceM(pose.x_m, pose.y_m, g.x_m, g.y_m);
    cmd.v_mps = std::min(config_.max_v_mps * std::max(0.0, std::cos(error)),
                         config_.approach_gain * to_goal);
  }
  return cmd;
}

}  // namespace divnav::nav
