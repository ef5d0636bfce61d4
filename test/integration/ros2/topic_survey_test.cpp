// The topic survey behind `divnav ros2-topics` (stages/ros2/topic_survey.hpp): another
// participant's ROS 2 writers are seen with their ROS 2 names, types and QoS; this participant's
// own are left out.
#include "divnav/ros2/topic_survey.hpp"

#include <gtest/gtest.h>

#include "dds_test_support.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/ros2/ros2_types.hpp"

namespace divnav::ros2 {
namespace {

TEST(TopicSurvey, NamesRos2TypesAsRos2Does) {
  EXPECT_EQ(rosTypeOf("sensor_msgs::msg::dds_::Image_"), "sensor_msgs/msg/Image");
  EXPECT_EQ(rosTypeOf("divnav::msg::Observation"), "");
  EXPECT_EQ(rosTypeOf("::msg::dds_::X_"), "");
  EXPECT_EQ(rosTypeOf("a::msg::dds_::_"), "");
}

TEST(TopicSurvey, SeesAnotherParticipantsRos2WritersWithTheirQos) {
  auto dom = dds::testing::joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  auto robot = dds::Participant::create(dom->id);  // "the robot": another participant
  ASSERT_TRUE(robot);
  auto odom_t = dds::Topic<nav_msgs_msg_dds__Odometry_>::create(*robot, "rt/odom");
  auto cam_t = dds::Topic<sensor_msgs_msg_dds__Image_>::create(*robot, "rt/cam/image");
  auto own_t = dds::Topic<std_msgs_msg_dds__String_>::create(dom->participant, "rt/own");
  ASSERT_TRUE(odom_t && cam_t && own_t);
  const dds::QosBuilder be = dds::QosBuilder().bestEffort().keepLast(5);
  const dds::QosBuilder latched = dds::QosBuilder().reliable().transientLocal(1);
  const dds_entity_t w1 = dds_create_writer(robot->handle(), odom_t->handle(), be.get(), nullptr);
  const dds_entity_t w2 =
      dds_create_writer(robot->handle(), cam_t->handle(), latched.get(), nullptr);
  const dds_entity_t w3 =
      dds_create_writer(dom->participant.handle(), own_t->handle(), nullptr, nullptr);
  ASSERT_GT(w1, 0);
  ASSERT_GT(w2, 0);
  ASSERT_GT(w3, 0);
  std::vector<SurveyedTopic> seen;
  // Discovery of a participant in the same process is immediate; up to 10 rounds of 0.5 s.
  for (int round = 0; round < 10; ++round) {
    auto s = surveyTopics(dom->participant, 0.5);
    ASSERT_TRUE(s) << s.status().toString();
    seen = *s;
    int found = 0;
    for (const auto& t : seen) found += t.ros_topic == "/odom" || t.ros_topic == "/cam/image";
    if (found == 2) break;
  }
  const SurveyedTopic* odom = nullptr;
  const SurveyedTopic* cam = nullptr;
  for (const auto& t : seen) {
    if (t.ros_topic == "/odom") odom = &t;
    if (t.ros_topic == "/cam/image") cam = &t;
    EXPECT_NE(t.ros_topic, "/own") << "this participant's own writer is not listed";
  }
  ASSERT_NE(odom, nullptr);
  ASSERT_NE(cam, nullptr);
  EXPECT_EQ(odom->ros_type, "nav_msgs/msg/Odometry");
  EXPECT_TRUE(odom->known);
  EXPECT_FALSE(odom->reliable);
  EXPECT_EQ(cam->ros_type, "sensor_msgs/msg/Image");
  EXPECT_TRUE(cam->reliable);
  EXPECT_TRUE(cam->transient_local);
  EXPECT_EQ(cam->writers, 1);
}

}  // namespace
}  // namespace divnav::ros2
