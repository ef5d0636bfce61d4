#include "divnav/robot_io/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace divnav::robot_io {

namespace {

Status bad(const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, "path follower: " + what);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

double clampAbs(double v, double limit) { return std::clamp(v, -limit, limit); }

struct Point {
  double x = 0.0, y = 0.0;
};

/// The point `ahead_m` along the path (arc length) from the point of the path closest to p.
Point lookaheadPoint(std::span<const nav::Waypoint> path, Point p, double ahead_m) {
  if (path.size() == 1) return {path[0].x_m, path[0].y_m};
  // Closest point: segment index and the fraction along it (the first of equal distances).
  std::size_t seg = 0;
  double frac = 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double ax = path[i].x_m, ay = path[i].y_m;
    const double dx = path[i + 1].x_m - ax, dy = path[i + 1].y_m - ay;
    const double len2 = dx * dx + dy * dy;
    const double t =
        len2 > 0.0 ? std::clamp(((p.x - ax) * dx + (p.y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
    const double d = std::hypot(ax + t * dx - p.x, ay + t * dy - p.y);
    if (d < best) {
      best = d;
      seg = i;
      frac = t;
    }
  }
  double left = ahead_m;
  for (std::size_t i = seg; i + 1 < path.size(); ++i) {
    const double ax = path[i].x_m, ay = path[i].y_m;
    const double dx = path[i + 1].x_m - ax, dy = path[i + 1].y_m - ay;
    const double len = std::hypot(dx, dy);
    const double start = i == seg ? frac * len : 0.0;
    if (len - start >= left && len > 0.0) {
      const double t = (start + left) / len;
      return {ax + t * dx, ay + t * dy};
    }
    left -= len - start;
  }
  return {path.back().x_m, path.back().y_m};
}

}  // namespace

const char* baseKindName(BaseKind kind) noexcept {
  return kind == BaseKind::kHolonomic ? "holonomic" : "differential";
}

const char* followStateName(FollowState state) noexcept {
  switch (state) {
    case FollowState::kFollowing:
      return "following";
    case FollowState::kTurningInPlace:
      return "turning_in_place";
    case FollowState::kGoalReached:
      return "goal_reached";
    case FollowState::kNoPath:
      return "no_path";
    case FollowState::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

Status PathFollowerConfig::validate() const {
  if (!positive(max_linear_mps)) return bad("max_linear_mps must be finite and > 0");
  if (!positive(max_angular_radps)) return bad("max_angular_radps must be finite and > 0");
  if (!positive(max_lateral_mps)) return bad("max_lateral_mps must be finite and > 0");
  if (!positive(lookahead_m)) return bad("lookahead_m must be finite and > 0");
  if (!nonNegative(goal_tolerance_m)) return bad("goal_tolerance_m must be finite and >= 0");
  if (!nonNegative(heading_gain)) return bad("heading_gain must be finite and >= 0");
  if (!(rotate_in_place_rad > 0.0 && rotate_in_place_rad <= std::numbers::pi)) {
    return bad("rotate_in_place_rad must be in (0, pi]");
  }
  return Status::ok();
}

VelocityCommand followPath(const PathFollowerConfig& c, const nav::Pose2D& base,
                           std::span<const nav::Waypoint> path) noexcept {
  VelocityCommand cmd;
  if (!base.isFinite()) {
    cmd.state = FollowState::kInvalidInput;
    return cmd;
  }
  for (const nav::Waypoint& w : path) {
    if (!std::isfinite(w.x_m) || !std::isfinite(w.y_m)) {
      cmd.state = FollowState::kInvalidInput;
      return cmd;
    }
  }
  if (path.empty()) {
    cmd.state = FollowState::kNoPath;
    return cmd;
  }
  const double to_goal = std::hypot(path.back().x_m - base.x_m, path.back().y_m - base.y_m);
  if (to_goal <= c.goal_tolerance_m) {
    cmd.state = FollowState::kGoalReached;
    return cmd;
  }
  Point target = lookaheadPoint(path, {base.x_m, base.y_m}, c.lookahead_m);
  double dx = target.x - base.x_m, dy = target.y - base.y_m;
  if (std::hypot(dx, dy) < 1e-9) {  // on the target (a path that doubles back): aim at the goal
    dx = path.back().x_m - base.x_m;
    dy = path.back().y_m - base.y_m;
  }
  // The target in the base frame.
  const double cy = std::cos(base.yaw_rad), sy = std::sin(base.yaw_rad);
  const double tx = cy * dx + sy * dy;
  const double ty = -sy * dx + cy * dy;
  const double d = std::hypot(tx, ty);
  const double bearing = std::atan2(ty, tx);
  const double speed = c.max_linear_mps * std::min(1.0, to_goal / c.lookahead_m);

  if (c.base == BaseKind::kHolonomic) {
    double vx = speed * tx / d, vy = speed * ty / d;
    const double scale = std::abs(vy) > c.max_lateral_mps ? c.max_lateral_mps / std::abs(vy) : 1.0;
    vx *= scale;
    vy *= scale;
    cmd.vx_mps = clampAbs(vx, c.max_linear_mps);
    cmd.vy_mps = clampAbs(vy, c.max_lateral_mps);
    cmd.wz_radps = clampAbs(c.heading_gain * bearing, c.max_angular_radps);
    cmd.state = FollowState::kFollowing;
    return cmd;
  }
  if (std::abs(bearing) > c.rotate_in_place_rad) {
    cmd.wz_radps = clampAbs(c.heading_gain * bearing, c.max_angular_radps);
    cmd.state = FollowState::kTurningInPlace;
    return cmd;
  }
  const double curvature = 2.0 * ty / (d * d);
  double vx = speed;
  double wz = curvature * vx;
  if (std::abs(wz) > c.max_angular_radps) {
    vx *= c.max_angular_radps / std::abs(wz);
    wz = std::copysign(c.max_angular_radps, wz);
  }
  cmd.vx_mps = vx;
  cmd.wz_radps = wz;
  cmd.state = FollowState::kFollowing;
  return cmd;
}

}  // namespace divnav::robot_io
