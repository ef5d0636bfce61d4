#include "divnav/ros2/topic_survey.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include "divnav/dds/dds_status.hpp"

namespace divnav::ros2 {

namespace {

/// The ROS 2 types divnav has (idl/ros2), by DDS type name.
bool knownType(const std::string& dds_type) {
  static const char* const kKnown[] = {
      "builtin_interfaces::msg::dds_::Time_",
      "builtin_interfaces::msg::dds_::Duration_",
      "std_msgs::msg::dds_::Header_",
      "std_msgs::msg::dds_::String_",
      "std_msgs::msg::dds_::ColorRGBA_",
      "geometry_msgs::msg::dds_::Point_",
      "geometry_msgs::msg::dds_::Quaternion_",
      "geometry_msgs::msg::dds_::Pose_",
      "geometry_msgs::msg::dds_::PoseWithCovariance_",
      "geometry_msgs::msg::dds_::Vector3_",
      "geometry_msgs::msg::dds_::Twist_",
      "geometry_msgs::msg::dds_::TwistWithCovariance_",
      "geometry_msgs::msg::dds_::Transform_",
      "geometry_msgs::msg::dds_::TransformStamped_",
      "geometry_msgs::msg::dds_::PoseStamped_",
      "sensor_msgs::msg::dds_::Image_",
      "sensor_msgs::msg::dds_::CompressedImage_",
      "sensor_msgs::msg::dds_::CameraInfo_",
      "sensor_msgs::msg::dds_::RegionOfInterest_",
      "nav_msgs::msg::dds_::MapMetaData_",
      "nav_msgs::msg::dds_::OccupancyGrid_",
      "nav_msgs::msg::dds_::Odometry_",
      "nav_msgs::msg::dds_::Path_",
      "tf2_msgs::msg::dds_::TFMessage_",
      "visualization_msgs::msg::dds_::UVCoordinate_",
      "visualization_msgs::msg::dds_::MeshFile_",
      "visualization_msgs::msg::dds_::Marker_",
      "visualization_msgs::msg::dds_::MarkerArray_",
  };
  return std::find(std::begin(kKnown), std::end(kKnown), dds_type) != std::end(kKnown);
}

}  // namespace

std::string rosTypeOf(const std::string& t) {
  // pkg::msg::dds_::Type_
  const auto a = t.find("::msg::dds_::");
  if (a == std::string::npos || a == 0 || t.size() <= a + 14 || t.back() != '_') return "";
  return t.substr(0, a) + "/msg/" + t.substr(a + 13, t.size() - a - 14);
}

Expected<std::vector<SurveyedTopic>> surveyTopics(const dds::Participant& participant,
                                                  double seconds) {
  const dds_entity_t reader =
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (reader < 0) return dds::statusFromDds(reader, "dds_create_reader(DCPSPublication)");
  dds_guid_t own{};
  (void)dds_get_guid(participant.handle(), &own);
  std::map<std::string, SurveyedTopic> seen;
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(std::max(0.0, seconds));
  do {
    void* buf[16] = {};
    dds_sample_info_t info[16];
    const dds_return_t n = dds_take(reader, buf, info, 16, 16);
    if (n < 0) {
      dds_delete(reader);
      return dds::statusFromDds(n, "dds_take(DCPSPublication)");
    }
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(buf[i]);
      if (e->topic_name == nullptr || e->type_name == nullptr) continue;
      if (std::equal(std::begin(own.v), std::end(own.v), std::begin(e->participant_key.v))) {
        continue;
      }
      SurveyedTopic& t = seen[e->topic_name];
      t.dds_topic = e->topic_name;
      t.dds_type = e->type_name;
      t.ros_topic = t.dds_topic.rfind("rt/", 0) == 0 ? t.dds_topic.substr(2) : "";
      t.ros_type = rosTypeOf(t.dds_type);
      t.known = knownType(t.dds_type);
      ++t.writers;
      dds_reliability_kind_t rk{};
      dds_duration_t blocking = 0;
      if (e->qos != nullptr && dds_qget_reliability(e->qos, &rk, &blocking) &&
          rk == DDS_RELIABILITY_RELIABLE) {
        t.reliable = true;
      }
      dds_durability_kind_t dk{};
      if (e->qos != nullptr && dds_qget_durability(e->qos, &dk) &&
          dk == DDS_DURABILITY_TRANSIENT_LOCAL) {
        t.transient_local = true;
      }
    }
    if (n > 0) (void)dds_return_loan(reader, buf, n);
    if (n < 16) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < until);
  dds_delete(reader);
  std::vector<SurveyedTopic> out;
  for (auto& [name, t] : seen) out.push_back(std::move(t));
  return out;
}

}  // namespace divnav::ros2
