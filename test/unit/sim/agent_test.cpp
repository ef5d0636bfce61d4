// SIMULATION ONLY: the simulated agent's pose, actions and collisions.
#include "divnav/sim/agent.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "divnav/core/rigid_pose.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

TEST(Agent, CameraPoseIsRigidLevelAndLooksAlongYaw) {
  AgentConfig c;
  for (const double yaw : {0.0, 0.7, -2.0, M_PI}) {
    const Eigen::Matrix4d T = cameraPose({1.0, 2.0, yaw}, c);
    EXPECT_TRUE(validateRigidTransform(T).isOk());
    EXPECT_NEAR(std::remainder(opticalAxisYaw(T) - yaw, 2 * M_PI), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(T(2, 3), 0.88);
    // Camera y (down) is world -z; camera x (right) is horizontal and to the right of forward.
    EXPECT_NEAR(T(2, 1), -1.0, 1e-12);
    EXPECT_NEAR(T(2, 0), 0.0, 1e-12);
    const Eigen::Vector3d right = T.block<3, 1>(0, 0), fwd = T.block<3, 1>(0, 2);
    EXPECT_NEAR(fwd.cross(right).z(), -1.0, 1e-12);  // right is clockwise from forward (z up)
  }
  c.camera_pitch_deg = 30.0;
  const Eigen::Matrix4d T = cameraPose({0, 0, 0}, c);
  EXPECT_TRUE(validateRigidTransform(T).isOk());
  EXPECT_NEAR(T(2, 2), -0.5, 1e-12);  // optical axis tilted 30 deg down
}

TEST(Agent, DiscreteActionsMoveAndTurn) {
  const Scene s = testing::makeEmptyRoom();
  Agent a(s, AgentConfig{});
  ASSERT_TRUE(a.reset({2.0, 2.0, 0.0}).isOk());
  const StepOutcome o = a.act(DiscreteAction::kMoveForward);
  EXPECT_FALSE(o.collided);
  EXPECT_NEAR(o.moved_m, 0.25, 1e-9);
  EXPECT_NEAR(a.pose().x_m, 2.25, 1e-9);
  a.act(DiscreteAction::kTurnLeft);
  EXPECT_NEAR(a.pose().yaw_rad, 15.0 * M_PI / 180.0, 1e-12);
  a.act(DiscreteAction::kTurnRight);
  a.act(DiscreteAction::kTurnRight);
  EXPECT_NEAR(a.pose().yaw_rad, -15.0 * M_PI / 180.0, 1e-12);
}

TEST(Agent, WallsStopTheAgentAtItsRadius) {
  const Scene s = testing::makeEmptyRoom();  // east wall inner face at x = 5.95
  Agent a(s, AgentConfig{});
  ASSERT_TRUE(a.reset({5.0, 2.0, 0.0}).isOk());
  bool collided = false;
  for (int i = 0; i < 10; ++i) collided = a.act(DiscreteAction::kMoveForward).collided || collided;
  EXPECT_TRUE(collided);
  EXPECT_LE(a.pose().x_m, 5.95 - 0.2 + 1e-9);
  EXPECT_GE(a.pose().x_m, 5.95 - 0.2 - 0.011);
}

TEST(Agent, FurnitureBlocksButRugsDoNot) {
  Scene s = testing::makeEmptyRoom();
  testing::addBox(s, "rug", InstanceKind::kFurniture, {2.5, 1.0, 0.0}, {3.5, 3.0, 0.01});
  testing::addBox(s, "table", InstanceKind::kFurniture, {4.0, 1.0, 0.0}, {4.5, 3.0, 0.75});
  Agent a(s, AgentConfig{});
  EXPECT_TRUE(a.isFree(3.0, 2.0));    // on the rug
  EXPECT_FALSE(a.isFree(3.9, 2.0));   // 0.1 m from the table
  EXPECT_FALSE(a.isFree(-1.0, 2.0));  // outside the house
  EXPECT_EQ(a.reset({4.2, 2.0, 0.0}).code(), ErrorCode::kInvalidArgument);
}

TEST(Agent, VelocityCommandsIntegrateAndRejectBadInput) {
  const Scene s = testing::makeEmptyRoom();
  Agent a(s, AgentConfig{});
  ASSERT_TRUE(a.reset({2.0, 2.0, 0.0}).isOk());
  auto o = a.applyVelocity(0.5, 0.0, 0.5);
  ASSERT_TRUE(o.hasValue());
  EXPECT_NEAR(a.pose().x_m, 2.25, 1e-9);
  // A quarter circle of radius 1 m: v = pi/2, omega = pi/2 for 1 s.
  ASSERT_TRUE(a.reset({2.0, 1.0, 0.0}).isOk());
  ASSERT_TRUE(a.applyVelocity(M_PI / 2, M_PI / 2, 1.0).hasValue());
  EXPECT_NEAR(a.pose().x_m, 3.0, 2e-3);
  EXPECT_NEAR(a.pose().y_m, 2.0, 2e-3);
  EXPECT_NEAR(a.pose().yaw_rad, M_PI / 2, 1e-9);
  const AgentPose before = a.pose();
  EXPECT_EQ(a.applyVelocity(NAN, 0, 0.1).status().code(), ErrorCode::kNonFinite);
  EXPECT_EQ(a.applyVelocity(0.1, 0, -1).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(a.applyVelocity(50, 0, 0.1).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(a.reset({NAN, 0, 0}).code(), ErrorCode::kNonFinite);
  EXPECT_EQ(a.pose().x_m, before.x_m);
  EXPECT_EQ(a.pose().yaw_rad, before.yaw_rad);
}

}  // namespace
}  // namespace divnav::sim
