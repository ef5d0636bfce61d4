#pragma once
/// @file agent.hpp
/// SIMULATION ONLY. The simulated agent: a disc on the floor with a camera at a fixed height,
/// moved by discrete actions (forward 0.25 m, turn 15 deg) or velocity commands, and stopped by
/// walls and furniture.
///
/// Pose: (x_m, y_m) in the world frame, yaw_rad about +z (0 = looking along +x, positive = turning
/// left). The camera frame C is x right, y down, z forward (optical axis); T_W_C maps C to W.

#include <Eigen/Core>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::sim {

struct AgentPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct AgentConfig {
  double radius_m = 0.2;
  double camera_height_m = 0.88;
  double camera_pitch_deg = 0.0;  ///< Positive tilts the camera down.
  double forward_step_m = 0.25;
  double turn_step_deg = 15.0;
  double body_height_m = 1.5;   ///< Boxes entirely above this do not block (lintels, shelves).
  double step_height_m = 0.05;  ///< Boxes entirely below this do not block (rugs).
  double collision_substep_m = 0.01;
  double max_speed_mps = 2.0;  ///< Velocity commands beyond this are rejected.
  double max_turn_rate_rps = 3.0;

  Status validate() const;
};

enum class DiscreteAction { kMoveForward, kTurnLeft, kTurnRight };

/// What one action or velocity command did.
struct StepOutcome {
  bool collided = false;  ///< Translation was cut short by an obstacle.
  double moved_m = 0.0;   ///< Distance actually travelled.
};

/// Camera-to-world transform of a camera at `pose`, height and pitch from `config`.
Eigen::Matrix4d cameraPose(const AgentPose& pose, const AgentConfig& config);

/// The floor footprints that block the agent (walls, furniture and objects between step height
/// and body height), as xy boxes.
class ObstacleMap {
 public:
  ObstacleMap(const Scene& scene, const AgentConfig& config);
  /// True if a disc of radius_m at (x, y) is inside some room and touches no obstacle.
  /// Thread safe (const).
  bool discFree(double x_m, double y_m, double radius_m) const noexcept;

 private:
  struct Rect2 {
    double x0, y0, x1, y1;
  };
  std::vector<Rect2> obstacles_;
  std::vector<Rect2> rooms_;
};

/// The agent in a scene. The scene must outlive it. NOT thread safe.
class Agent {
 public:
  Agent(const Scene& scene, const AgentConfig& config);

  const AgentConfig& config() const noexcept { return config_; }
  const AgentPose& pose() const noexcept { return pose_; }
  /// Places the agent; kInvalidArgument (pose unchanged) if non-finite or in collision.
  Status reset(const AgentPose& pose);
  /// One discrete action. Forward moves in substeps and stops at the last free one.
  StepOutcome act(DiscreteAction action);
  /// Unicycle motion for dt_s with speed v_mps and turn rate omega_rps, integrated in substeps;
  /// translation stops at an obstacle, rotation continues. Rejects non-finite values, dt <= 0 or
  /// above 1 s, and speeds above the configured maxima (pose unchanged).
  Expected<StepOutcome> applyVelocity(double v_mps, double omega_rps, double dt_s);
  /// T_W_C of the camera at the current pose.
  Eigen::Matrix4d T_W_C() const { return cameraPose(pose_, config_); }
  /// True if the agent could stand at (x, y).
  bool isFree(double x_m, double y_m) const noexcept {
    return obstacles_.discFree(x_m, y_m, config_.radius_m);
  }

 private:
  double translate(double distance_m, double heading_rad, bool& collided);

  AgentConfig config_;
  ObstacleMap obstacles_;
  AgentPose pose_;
};

/// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad) noexcept;

}  // namespace divnav::sim
