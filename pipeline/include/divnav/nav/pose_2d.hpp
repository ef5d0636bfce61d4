#pragma once
/// @file pose_2d.hpp
/// The planar agent pose and world waypoints used by the navigation code.
/// Pose convention (same as the simulator): (x_m, y_m) in the world frame, yaw_rad about +z,
/// 0 = facing +x, positive = counter-clockwise (turning left).

#include <cmath>

namespace divnav::nav {

struct Pose2D {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  bool isFinite() const noexcept {
    return std::isfinite(x_m) && std::isfinite(y_m) && std::isfinite(yaw_rad);
  }
};

/// A point in the world frame (metres).
struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
  bool operator==(const Waypoint&) const = default;
};

/// Euclidean distance between two world points.
inline double distanceM(double ax_m, double ay_m, double bx_m, double by_m) noexcept {
  return std::hypot(ax_m - bx_m, ay_m - by_m);
}

/// Wraps an angle to (-pi, pi].
double wrapAngleRad(double angle_rad) noexcept;

}  // namespace divnav::nav
