// followPath (robot_io/path_follower.hpp): pure pursuit on a differential and a holonomic base,
// against commands worked out by hand; zero for an empty path, a reached goal, non-finite input.
#include "divnav/robot_io/path_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace divnav::robot_io {
namespace {

constexpr double kEps = 1e-9;

PathFollowerConfig differential() {
  PathFollowerConfig c;
  c.max_linear_mps = 0.5;
  c.max_angular_radps = 1.0;
  c.lookahead_m = 1.0;
  c.goal_tolerance_m = 0.2;
  c.heading_gain = 1.5;
  c.rotate_in_place_rad = std::atan(1.0);  // pi/4
  return c;
}

PathFollowerConfig holonomic() {
  PathFollowerConfig c = differential();
  c.base = BaseKind::kHolonomic;
  c.max_lateral_mps = 0.3;
  c.max_angular_radps = 3.0;
  return c;
}

void expectCommand(const VelocityCommand& got, double vx, double vy, double wz, FollowState state) {
  EXPECT_NEAR(got.vx_mps, vx, kEps);
  EXPECT_NEAR(got.vy_mps, vy, kEps);
  EXPECT_NEAR(got.wz_radps, wz, kEps);
  EXPECT_EQ(got.state, state) << followStateName(got.state);
}

TEST(PathFollower, StraightAheadIsFullSpeedWithoutTurning) {
  const std::vector<nav::Waypoint> path{{0, 0}, {5, 0}};
  expectCommand(followPath(differential(), {0, 0, 0}, path), 0.5, 0, 0, FollowState::kFollowing);
  expectCommand(followPath(holonomic(), {0, 0, 0}, path), 0.5, 0, 0, FollowState::kFollowing);
  // The same in a rotated frame: base at (1, 1) facing +y, path along +y.
  const std::vector<nav::Waypoint> up{{1, 1}, {1, 6}};
  expectCommand(followPath(differential(), {1, 1, std::acos(0.0)}, up), 0.5, 0, 0,
                FollowState::kFollowing);
}

TEST(PathFollower, ArcThroughTheLookaheadPoint) {
  // Path 0.5 m to the left: closest point (0, 0.5), target 1 m on: (1, 0.5) in the base frame.
  // Curvature 2 * 0.5 / 1.25 = 0.8; wz = 0.8 * 0.5 = 0.4.
  const std::vector<nav::Waypoint> path{{0, 0.5}, {5, 0.5}};
  expectCommand(followPath(differential(), {0, 0, 0}, path), 0.5, 0, 0.4, FollowState::kFollowing);
  // Around a corner: from (0.5, 0), 0.5 m to (1, 0), then 0.3 m up: target (1, 0.3);
  // (0.5, 0.3): curvature 0.6 / 0.34, wz = 0.5 * 0.6 / 0.34.
  PathFollowerConfig c = differential();
  c.lookahead_m = 0.8;
  const std::vector<nav::Waypoint> corner{{0, 0}, {1, 0}, {1, 2}};
  expectCommand(followPath(c, {0.5, 0, 0}, corner), 0.5, 0, 0.5 * 0.6 / 0.34,
                FollowState::kFollowing);
}

TEST(PathFollower, LimitsClampKeepingTheArc) {
  PathFollowerConfig c = differential();
  c.max_angular_radps = 0.2;  // the arc above needs 0.4: both halved
  const std::vector<nav::Waypoint> path{{0, 0.5}, {5, 0.5}};
  expectCommand(followPath(c, {0, 0, 0}, path), 0.25, 0, 0.2, FollowState::kFollowing);
  // Holonomic, target straight left: vy = 0.5 clamped to the lateral 0.3, wz = 1.5 * pi/2.
  const std::vector<nav::Waypoint> left{{0, 0}, {0, 5}};
  expectCommand(followPath(holonomic(), {0, 0, 0}, left), 0, 0.3, 1.5 * std::acos(0.0),
                FollowState::kFollowing);
  // Diagonal (45 deg): (0.3536, 0.3536) scaled together to (0.3, 0.3); wz = 1.5 * pi/4 = 1.178
  // clamped to 1.0.
  PathFollowerConfig h = holonomic();
  h.max_angular_radps = 1.0;
  const std::vector<nav::Waypoint> diag{{0, 0}, {3, 3}};
  expectCommand(followPath(h, {0, 0, 0}, diag), 0.3, 0.3, 1.0, FollowState::kFollowing);
  // Within one lookahead of the goal the speed drops: 1 m to go, lookahead 2 m: 0.25.
  PathFollowerConfig near = differential();
  near.lookahead_m = 2.0;
  expectCommand(followPath(near, {4, 0, 0}, std::vector<nav::Waypoint>{{0, 0}, {5, 0}}), 0.25, 0, 0,
                FollowState::kFollowing);
}

TEST(PathFollower, GoalBehindTurnsInPlaceOnADifferentialBaseAndMovesOnAHolonomicOne) {
  // Target 1 m along (0,0) -> (-3,1): bearing atan2(1, -3) = pi - atan(1/3) (behind, left).
  const std::vector<nav::Waypoint> path{{0, 0}, {-3, 1}};
  const double bearing = std::atan2(1.0, -3.0);
  expectCommand(followPath(differential(), {0, 0, 0}, path), 0, 0, 1.0,  // 1.5 * 2.82 clamped
                FollowState::kTurningInPlace);
  PathFollowerConfig slow = differential();
  slow.heading_gain = 0.2;
  expectCommand(followPath(slow, {0, 0, 0}, path), 0, 0, 0.2 * bearing,
                FollowState::kTurningInPlace);
  // Holonomic: straight there, (-3, 1) / sqrt(10) * 0.5 = (-0.4743, 0.1581), lateral within 0.3;
  // wz 1.5 * 2.82 clamped to 3.
  const double n = std::sqrt(10.0);
  expectCommand(followPath(holonomic(), {0, 0, 0}, path), -1.5 / n, 0.5 / n, 3.0,
                FollowState::kFollowing);
  // Goal straight to the right of a holonomic base: lateral only, turning right.
  expectCommand(followPath(holonomic(), {0, 0, 0}, std::vector<nav::Waypoint>{{0, 0}, {0, -5}}), 0,
                -0.3, -1.5 * std::acos(0.0), FollowState::kFollowing);
}

TEST(PathFollower, ZeroWhenThereIsNothingToDo) {
  const std::vector<nav::Waypoint> path{{0, 0}, {5, 0}};
  expectCommand(followPath(differential(), {4.85, 0.1, 1.0}, path), 0, 0, 0,
                FollowState::kGoalReached);  // 0.18 m from the goal, tolerance 0.2
  expectCommand(followPath(holonomic(), {5, 0, 0}, path), 0, 0, 0, FollowState::kGoalReached);
  expectCommand(followPath(differential(), {0, 0, 0}, {}), 0, 0, 0, FollowState::kNoPath);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expectCommand(followPath(differential(), {nan, 0, 0}, path), 0, 0, 0, FollowState::kInvalidInput);
  expectCommand(followPath(holonomic(), {0, 0, inf}, path), 0, 0, 0, FollowState::kInvalidInput);
  const std::vector<nav::Waypoint> bad{{0, 0}, {nan, 1}, {5, 0}};
  expectCommand(followPath(differential(), {0, 0, 0}, bad), 0, 0, 0, FollowState::kInvalidInput);
}

TEST(PathFollower, ASingleWaypointIsTheTarget) {
  // (2, 0) from (0, 0) facing +x: straight at it.
  expectCommand(followPath(differential(), {0, 0, 0}, std::vector<nav::Waypoint>{{2, 0}}), 0.5, 0,
                0, FollowState::kFollowing);
}

TEST(PathFollower, ConfigIsValidated) {
  EXPECT_TRUE(PathFollowerConfig().validate());
  auto with = [](auto change) {
    PathFollowerConfig c;
    change(c);
    return c.validate();
  };
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.max_linear_mps = 0; }));
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.max_angular_radps = -1; }));
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.max_lateral_mps = 0; }));
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.lookahead_m = std::nan(""); }));
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.goal_tolerance_m = -0.1; }));
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.heading_gain = INFINITY; }));
  EXPECT_FALSE(with([](PathFollowerConfig& c) { c.rotate_in_place_rad = 4.0; }));
  const Status s = with([](PathFollowerConfig& c) { c.lookahead_m = 0; });
  EXPECT_NE(s.message().find("lookahead_m"), std::string::npos) << s.toString();
}

}  // namespace
}  // namespace divnav::robot_io
