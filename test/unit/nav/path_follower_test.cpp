#include "divnav/nav/path_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace divnav::nav {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Waypoint> line(double x0, double y0, double x1, double y1, int n) {
  std::vector<Waypoint> w;
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    w.push_back({x0 + t * (x1 - x0), y0 + t * (y1 - y0)});
  }
  return w;
}

FollowerAction action(PathFollower& f, Pose2D p) {
  auto a = f.nextAction(p);
  EXPECT_TRUE(a.hasValue()) << a.status().toString();
  return a.hasValue() ? *a : FollowerAction::kStop;
}

TEST(PathFollower, DiscreteActionsTurnTowardTheLookaheadThenGoForward) {
  PathFollower f;
  ASSERT_TRUE(f.setPath(line(0, 0, 3, 0, 30)).isOk());
  EXPECT_EQ(action(f, {0, 0, 0}), FollowerAction::kForward);
  EXPECT_EQ(action(f, {0, 0, 5 * kDeg}), FollowerAction::kForward);     // Within half a step.
  EXPECT_EQ(action(f, {0, 0, -30 * kDeg}), FollowerAction::kTurnLeft);  // Path is to the left.
  EXPECT_EQ(action(f, {0, 0, 30 * kDeg}), FollowerAction::kTurnRight);
  EXPECT_EQ(action(f, {0, 0, 179 * kDeg}), FollowerAction::kTurnRight);
  EXPECT_EQ(action(f, {0, 0, -179 * kDeg}), FollowerAction::kTurnLeft);
  EXPECT_EQ(action(f, {2.6, 0.1, 0}), FollowerAction::kStop);  // Within 0.5 m of the end.
  EXPECT_TRUE(f.goalReached({2.6, 0.1, 0}));
  EXPECT_FALSE(f.goalReached({2.4, 0.0, 0}));
}

TEST(PathFollower, LookaheadIsTheFirstPointAtLeastLookaheadAwayAndProgressIsMonotonic) {
  FollowerConfig cfg;
  cfg.lookahead_m = 0.5;
  PathFollower f;
  ASSERT_TRUE(f.setConfig(cfg).isOk());
  ASSERT_TRUE(f.setPath(line(0, 0, 3, 0, 30)).isOk());
  auto la = f.lookahead({1.0, 0.0, 0});
  ASSERT_TRUE(la.hasValue());
  EXPECT_NEAR(la->x_m, 1.5, 1e-9);
  EXPECT_EQ(f.progressIndex(), 10u);
  // Going back does not reduce the progress.
  la = f.lookahead({0.2, 0.0, 0});
  EXPECT_EQ(f.progressIndex(), 10u);
  // Near the end the lookahead is the last waypoint.
  la = f.lookahead({2.8, 0.0, 0});
  EXPECT_NEAR(la->x_m, 3.0, 1e-9);
}

TEST(PathFollower, VelocityCommandsRespectLimitsAndSlowDownAtTheGoal) {
  FollowerConfig cfg;
  cfg.max_v_mps = 0.4;
  cfg.max_omega_rps = 0.8;
  PathFollower f;
  ASSERT_TRUE(f.setConfig(cfg).isOk());
  ASSERT_TRUE(f.setPath(line(0, 0, 4, 0, 40)).isOk());
  auto v = f.nextVelocity({0, 0, 0});
  ASSERT_TRUE(v.hasValue());
  EXPECT_NEAR(v->v_mps, 0.4, 1e-9);
  EXPECT_NEAR(v->omega_rps, 0.0, 1e-9);
  v = f.nextVelocity({0, 0, -0.3});  // Path to the left: positive omega, reduced speed.
  EXPECT_GT(v->omega_rps, 0.0);
  EXPECT_LE(v->omega_rps, 0.8);
  EXPECT_LT(v->v_mps, 0.4);
  v = f.nextVelocity({0, 0, 2.0});  // Large error: turn in place at the limit.
  EXPECT_DOUBLE_EQ(v->v_mps, 0.0);
  EXPECT_DOUBLE_EQ(v->omega_rps, -0.8);
  v = f.nextVelocity({3.4, 0, 0});  // 0.6 m from the end: v <= 0.6 * gain 1.
  EXPECT_LE(v->v_mps, 0.4);
  v = f.nextVelocity({3.6, 0, 0});  // Reached.
  EXPECT_DOUBLE_EQ(v->v_mps, 0.0);
  EXPECT_DOUBLE_EQ(v->omega_rps, 0.0);
  FollowerConfig slow = cfg;
  slow.goal_tolerance_m = 0.1;
  slow.approach_gain = 0.5;
  PathFollower g;
  ASSERT_TRUE(g.setConfig(slow).isOk());
  ASSERT_TRUE(g.setPath(line(0, 0, 4, 0, 40)).isOk());
  v = g.nextVelocity({3.6, 0, 0});
  EXPECT_NEAR(v->v_mps, 0.2, 1e-9);
}

TEST(PathFollower, ClosedLoopDiscreteActionsReachTheEndOfAnLShapedPath) {
  std::vector<Waypoint> path = line(0, 0, 3, 0, 30);
  const auto up = line(3, 0, 3, 3, 30);
  path.insert(path.end(), up.begin() + 1, up.end());
  FollowerConfig cfg;
  cfg.lookahead_m = 0.6;
  cfg.goal_tolerance_m = 0.3;
  PathFollower f;
  ASSERT_TRUE(f.setConfig(cfg).isOk());
  ASSERT_TRUE(f.setPath(path).isOk());
  Pose2D pose{0, 0, 0.5};
  int steps = 0;
  double max_deviation = 0.0;
  for (; steps < 200; ++steps) {
    const FollowerAction a = action(f, pose);
    if (a == FollowerAction::kStop) break;
    if (a == FollowerAction::kForward) {
      pose.x_m += 0.25 * std::cos(pose.yaw_rad);
      pose.y_m += 0.25 * std::sin(pose.yaw_rad);
    } else {
      pose.yaw_rad += (a == FollowerAction::kTurnLeft ? 15.0 : -15.0) * kDeg;
    }
    double d = 1e9;
    for (const auto& w : path) d = std::min(d, std::hypot(pose.x_m - w.x_m, pose.y_m - w.y_m));
    max_deviation = std::max(max_deviation, d);
  }
  EXPECT_LT(steps, 200);
  EXPECT_LE(std::hypot(pose.x_m - 3.0, pose.y_m - 3.0), 0.3);
  EXPECT_LT(max_deviation, 0.5);
}

TEST(PathFollower, ClosedLoopVelocityCommandsReachTheEndOfAnLShapedPath) {
  std::vector<Waypoint> path = line(0, 0, 3, 0, 30);
  const auto up = line(3, 0, 3, 3, 30);
  path.insert(path.end(), up.begin() + 1, up.end());
  FollowerConfig cfg;
  cfg.goal_tolerance_m = 0.2;
  cfg.max_v_mps = 0.5;
  cfg.max_omega_rps = 1.0;
  PathFollower f;
  ASSERT_TRUE(f.setConfig(cfg).isOk());
  ASSERT_TRUE(f.setPath(path).isOk());
  Pose2D pose{0, 0, -1.0};
  const double dt = 0.1;
  int steps = 0;
  double max_deviation = 0.0;
  for (; steps < 1000 && !f.goalReached(pose); ++steps) {
    auto cmd = f.nextVelocity(pose);
    ASSERT_TRUE(cmd.hasValue());
    EXPECT_LE(std::abs(cmd->v_mps), cfg.max_v_mps + 1e-12);
    EXPECT_LE(std::abs(cmd->omega_rps), cfg.max_omega_rps + 1e-12);
    EXPECT_GE(cmd->v_mps, 0.0);
    pose.yaw_rad += cmd->omega_rps * dt;
    pose.x_m += cmd->v_mps * dt * std::cos(pose.yaw_rad);
    pose.y_m += cmd->v_mps * dt * std::sin(pose.yaw_rad);
    double d = 1e9;
    for (const auto& w : path) d = std::min(d, std::hypot(pose.x_m - w.x_m, pose.y_m - w.y_m));
    max_deviation = std::max(max_deviation, d);
  }
  EXPECT_TRUE(f.goalReached(pose)) << steps;
  EXPECT_LT(steps, 400);  // 6 m at up to 0.5 m/s: 120 steps minimum.
  EXPECT_LT(max_deviation, 0.4);
}

TEST(PathFollower, BadInputIsRejected) {
  PathFollower f;
  EXPECT_EQ(f.nextAction({0, 0, 0}).status().code(), ErrorCode::kUnavailable);
  EXPECT_EQ(f.setPath({}).code(), ErrorCode::kInvalidArgument);
  std::vector<Waypoint> bad = {{0, 0}, {std::numeric_limits<double>::quiet_NaN(), 1}};
  EXPECT_EQ(f.setPath(bad).code(), ErrorCode::kNonFinite);
  EXPECT_FALSE(f.hasPath());
  ASSERT_TRUE(f.setPath(line(0, 0, 1, 0, 10)).isOk());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.nextAction({inf, 0, 0}).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(f.nextVelocity({0, 0, inf}).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_FALSE(f.goalReached({inf, 0, 0}));
  FollowerConfig cfg;
  cfg.max_waypoints = 5;
  PathFollower small;
  ASSERT_TRUE(small.setConfig(cfg).isOk());
  EXPECT_EQ(small.setPath(line(0, 0, 1, 0, 10)).code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav::nav
