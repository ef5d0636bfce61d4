// SIMULATION ONLY: the simulated agent's motion and collisions.
#include "divnav/sim/agent.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace divnav::sim {

double wrapAngle(double angle_rad) noexcept {
  double a = std::fmod(angle_rad + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

Status AgentConfig::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(radius_m) || !positive(camera_height_m) || !positive(forward_step_m) ||
      !positive(turn_step_deg) || !positive(body_height_m) || !positive(collision_substep_m) ||
      !positive(max_speed_mps) || !positive(max_turn_rate_rps)) {
    return {ErrorCode::kInvalidArgument, "agent config values must be finite and positive"};
  }
  if (!std::isfinite(camera_pitch_deg) || std::abs(camera_pitch_deg) > 80.0) {
    return {ErrorCode::kInvalidArgument, "agent camera_pitch_deg must be within +-80 deg"};
  }
  if (!std::isfinite(step_height_m) || step_height_m < 0.0 || step_height_m >= body_height_m) {
    return {ErrorCode::kInvalidArgument, "agent step_height_m must be in [0, body_height_m)"};
  }
  return Status::ok();
}

Eigen::Matrix4d cameraPose(const AgentPose& pose, const AgentConfig& config) {
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double pitch = config.camera_pitch_deg * M_PI / 180.0;
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const Eigen::Vector3d x_C(sy, -cy, 0.0);           // right
  const Eigen::Vector3d z_C(cp * cy, cp * sy, -sp);  // forward, tilted down by pitch
  const Eigen::Vector3d y_C = z_C.cross(x_C);        // down
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = x_C;
  T.block<3, 1>(0, 1) = y_C;
  T.block<3, 1>(0, 2) = z_C;
  T.block<3, 1>(0, 3) = Eigen::Vector3d(pose.x_m, pose.y_m, config.camera_height_m);
  return T;
}

ObstacleMap::ObstacleMap(const Scene& scene, const AgentConfig& config) {
  for (const auto& inst : scene.instances) {
    if (inst.category == "floor" || inst.category == "ceiling") continue;
    for (const auto& p : inst.parts) {
      if (p.min_m.z() >= config.body_height_m || p.max_m.z() <= config.step_height_m) continue;
      obstacles_.push_back({p.min_m.x(), p.min_m.y(), p.max_m.x(), p.max_m.y()});
    }
  }
  for (const auto& r : scene.rooms) rooms_.push_back({r.x_min_m, r.y_min_m, r.x_max_m, r.y_max_m});
}

bool ObstacleMap::discFree(double x, double y, double radius) const noexcept {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  bool in_room = false;
  for (const auto& r : rooms_) {
    if (x >= r.x0 && x <= r.x1 && y >= r.y0 && y <= r.y1) {
      in_room = true;
      break;
    }
  }
  if (!in_room) return false;
  const double r2 = radius * radius;
  for (const auto& o : obstacles_) {
    const double dx = std::max({o.x0 - x, 0.0, x - o.x1});
    const double dy = std::max({o.y0 - y, 0.0, y - o.y1});
    if (dx * dx + dy * dy < r2) return false;
  }
  return true;
}

Agent::Agent(const Scene& scene, const AgentConfig& config)
    : config_(config), obstacles_(scene, config) {}

Status Agent::reset(const AgentPose& pose) {
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.yaw_rad)) {
    return {ErrorCode::kNonFinite, "agent pose contains NaN or infinity"};
  }
  if (!isFree(pose.x_m, pose.y_m)) {
    return {ErrorCode::kInvalidArgument, "agent pose (" + std::to_string(pose.x_m) + ", " +
                                             std::to_string(pose.y_m) +
                                             ") is outside the house or in collision"};
  }
  pose_ = {pose.x_m, pose.y_m, wrapAngle(pose.yaw_rad)};
  return Status::ok();
}

double Agent::translate(double distance_m, double heading_rad, bool& collided) {
  const double step = config_.collision_substep_m;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(distance_m) / step)));
  const double dx = distance_m * std::cos(heading_rad) / n;
  const double dy = distance_m * std::sin(heading_rad) / n;
  double moved = 0.0;
  for (int i = 0; i < n; ++i) {
    const double nx = pose_.x_m + dx, ny = pose_.y_m + dy;
    if (!isFree(nx, ny)) {
      collided = true;
      break;
    }
    pose_.x_m = nx;
    pose_.y_m = ny;
    moved += std::abs(distance_m) / n;
  }
  return moved;
}

StepOutcome Agent::act(DiscreteAction action) {
  StepOutcome out;
  const double turn = config_.turn_step_deg * M_PI / 180.0;
  switch (action) {
    case DiscreteAction::kMoveForward:
      out.moved_m = translate(config_.forward_step_m, pose_.yaw_rad, out.collided);
      break;
    case DiscreteAction::kTurnLeft:
      pose_.yaw_rad = wrapAngle(pose_.yaw_rad + turn);
      break;
    case DiscreteAction::kTurnRight:
      pose_.yaw_rad = wrapAngle(pose_.yaw_rad - turn);
      break;
  }
  return out;
}

Expected<StepOutcome> Agent::applyVelocity(double v_mps, double omega_rps, double dt_s) {
  if (!std::isfinite(v_mps) || !std::isfinite(omega_rps) || !std::isfinite(dt_s)) {
    return Status{ErrorCode::kNonFinite, "velocity command contains NaN or infinity"};
  }
  if (dt_s <= 0.0 || dt_s > 1.0) {
    return Status{ErrorCode::kInvalidArgument, "velocity command dt_s must be in (0, 1] s"};
  }
  if (std::abs(v_mps) > config_.max_speed_mps || std::abs(omega_rps) > config_.max_turn_rate_rps) {
    return Status{ErrorCode::kInvalidArgument,
                  "velocity command exceeds the agent's limits (|v| <= " +
                      std::to_string(config_.max_speed_mps) +
                      " m/s, |omega| <= " + std::to_string(config_.max_turn_rate_rps) + " rad/s)"};
  }
  StepOutcome out;
  const double dist = std::abs(v_mps) * dt_s;
  const int n = std::max(1, static_cast<int>(std::ceil(dist / config_.collision_substep_m)));
  const double h = dt_s / n;
  bool blocked = false;
  for (int i = 0; i < n; ++i) {
    // Midpoint heading for this substep.
    const double heading = pose_.yaw_rad + 0.5 * omega_rps * h;
    if (!blocked) {
      bool collided = false;
      out.moved_m += translate(v_mps * h, heading, collided);
      if (collided) blocked = out.collided = true;
    }
    pose_.yaw_rad = wrapAngle(pose_.yaw_rad + omega_rps * h);
  }
  return out;
}

}  // namespace divnav::sim
