#include "sim_ros2_stream.hpp"

#include <cmath>
#include <cstring>
#include <ctime>

#include "divnav/dds/serialized.hpp"
#include "divnav/record/ros2_catalog.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/episode.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_random.hpp"

namespace divnav::cli {

namespace {

/// One ROS 2 channel of the file: its topic (for the serialiser) and channel id.
template <typename T>
struct Channel {
  dds::Topic<T> topic;
  std::uint16_t id = 0;
  std::uint32_t sequence = 0;
};

template <typename T>
Status openChannel(const dds::Participant& p, mcap::Writer& w, const std::string& ros_name,
                   const std::string& ros_type, Channel<T>& out) {
  const record::Ros2Type* type = record::findRos2Type(ros_type);
  if (type == nullptr) return Status(ErrorCode::kInternal, "sim-ros2: no type " + ros_type);
  auto topic = dds::Topic<T>::create(p, ros2::ddsTopicOf(ros_name));
  if (!topic) return topic.status();
  out.topic = std::move(*topic);
  const std::vector<std::uint8_t> text(type->ros2msg.begin(), type->ros2msg.end());
  auto schema = w.addSchema(type->name, "ros2msg", text);
  if (!schema) return schema.status();
  auto id = w.addChannel(*schema, ros_name, "cdr", {{"offered_qos_profiles", ""}});
  if (!id) return id.status();
  out.id = *id;
  return Status::ok();
}

template <typename T>
Status put(mcap::Writer& w, Channel<T>& c, const T& sample, std::int64_t stamp_ns) {
  auto bytes = dds::serializeSample(c.topic, sample);
  if (!bytes) return bytes.status();
  const auto t = static_cast<std::uint64_t>(stamp_ns);
  return w.write(c.id, ++c.sequence, t, t, bytes->data(), bytes->size());
}

}  // namespace

Expected<SimRos2StreamResult> writeSimRos2Stream(const dds::Participant& participant,
                                                 const SimRos2StreamOptions& o) {
  if (o.frames < 1) return Status(ErrorCode::kInvalidArgument, "sim-ros2: --frames must be >= 1");
  if (!(o.period_s > 0.0)) return Status(ErrorCode::kInvalidArgument, "sim-ros2: period <= 0");
  auto scene = o.scene_path.empty() ? sim::generateScene(o.seed) : sim::loadScene(o.scene_path);
  if (!scene) return scene.status();
  sim::RendererConfig rc;
  rc.camera.width_px = o.image_px;
  rc.camera.height_px = o.image_px;
  rc.camera.hfov_deg = o.hfov_deg;
  if (Status s = rc.validate(); !s) return s;
  auto renderer = sim::Renderer::create(*scene, rc);
  if (!renderer) return renderer.status();
  sim::AgentConfig ac;
  sim::Agent agent(*scene, ac);
  sim::EpisodeConfig ec;
  ec.count = 1;
  ec.seed = o.seed;
  auto episodes = sim::generateEpisodes(*scene, ec);
  if (!episodes) return episodes.status();
  if (episodes->empty()) return Status(ErrorCode::kInvalidArgument, "sim-ros2: no start pose");
  if (Status s = agent.reset(episodes->front().start); !s) return s;

  mcap::WriterOptions wo;
  wo.profile = "ros2";
  wo.compression = o.compression;
  wo.chunk_size = 4 << 20;
  auto writer = mcap::Writer::open(o.out_path, wo);
  if (!writer) return writer.status();
  mcap::Writer& w = **writer;
  Channel<sensor_msgs_msg_dds__Image_> color, depth;
  Channel<sensor_msgs_msg_dds__CameraInfo_> info;
  Channel<nav_msgs_msg_dds__Odometry_> odom;
  for (Status s :
       {openChannel(participant, w, o.color_topic, "sensor_msgs/msg/Image", color),
        openChannel(participant, w, o.depth_topic, "sensor_msgs/msg/Image", depth),
        openChannel(participant, w, o.camera_info_topic, "sensor_msgs/msg/CameraInfo", info),
        openChannel(participant, w, o.odometry_topic, "nav_msgs/msg/Odometry", odom)}) {
    if (!s) return s;
  }

  // base_link -> optical frame: the camera pose of a base at the origin facing +x.
  SimRos2StreamResult result;
  const Eigen::Matrix4d T_B_C = sim::cameraPose(sim::AgentPose{}, ac);
  result.camera_t_m = T_B_C.block<3, 1>(0, 3);
  result.camera_q = Eigen::Quaterniond(Eigen::Matrix3d(T_B_C.block<3, 3>(0, 0))).normalized();
  if (result.camera_q.w() < 0) result.camera_q.coeffs() *= -1.0;  // the same rotation, w >= 0

  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  result.first_stamp_ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  const auto period_ns = static_cast<std::int64_t>(std::llround(o.period_s * 1e9));

  char rgb8[] = "rgb8", f32[] = "32FC1", plumb[] = "plumb_bob", odom_frame[] = "odom",
       base_frame[] = "base_link", optical[] = "camera_color_optical_frame";
  sim::SimFrame frame;
  std::vector<std::uint8_t> depth_bytes;
  // Route: 12 turns of 30 degrees on the spot, then straight on (below).
  int turn_steps = 0, straight = 0;
  sim::SimRandom rng(sim::deriveSeed(o.seed, "sim-ros2-route"));
  for (int k = 0; k < o.frames; ++k) {
    const std::int64_t t_ns = result.first_stamp_ns + k * period_ns;
    if (Status s = renderer->render(agent.T_W_C(), frame); !s) return s;
    const CameraIntrinsics& K = frame.intrinsics;

    sensor_msgs_msg_dds__CameraInfo_ ci{};
    ci.header.stamp = ros2::rosTime(t_ns);
    ci.header.frame_id = optical;
    ci.width = static_cast<std::uint32_t>(K.width_px);
    ci.height = static_cast<std::uint32_t>(K.height_px);
    ci.distortion_model = plumb;
    double d[5] = {0, 0, 0, 0, 0};
    ci.d._buffer = d;
    ci.d._length = ci.d._maximum = 5;
    const double k9[9] = {K.fx_px, 0, K.cx_px, 0, K.fy_px, K.cy_px, 0, 0, 1};
    std::memcpy(ci.k, k9, sizeof k9);
    const double r9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::memcpy(ci.r, r9, sizeof r9);
    const double p12[12] = {K.fx_px, 0, K.cx_px, 0, 0, K.fy_px, K.cy_px, 0, 0, 0, 1, 0};
    std::memcpy(ci.p, p12, sizeof p12);

    const sim::AgentPose& pose = agent.pose();
    nav_msgs_msg_dds__Odometry_ od{};
    od.header.stamp = ros2::rosTime(t_ns);
    od.header.frame_id = odom_frame;
    od.child_frame_id = base_frame;
    od.pose.pose.position.x = pose.x_m;
    od.pose.pose.position.y = pose.y_m;
    od.pose.pose.orientation.z = std::sin(0.5 * pose.yaw_rad);
    od.pose.pose.orientation.w = std::cos(0.5 * pose.yaw_rad);

    sensor_msgs_msg_dds__Image_ c{};
    c.header.stamp = ros2::rosTime(t_ns);
    c.header.frame_id = optical;
    c.width = static_cast<std::uint32_t>(frame.width_px);
    c.height = static_cast<std::uint32_t>(frame.height_px);
    c.encoding = rgb8;
    c.step = 3 * c.width;
    c.data._buffer = frame.rgb.data();
    c.data._length = c.data._maximum = static_cast<std::uint32_t>(frame.rgb.size());
    sensor_msgs_msg_dds__Image_ dm = c;
    dm.encoding = f32;
    dm.step = 4 * c.width;
    depth_bytes.resize(frame.depth_m.size() * sizeof(float));
    std::memcpy(depth_bytes.data(), frame.depth_m.data(), depth_bytes.size());  // little endian
    dm.data._buffer = depth_bytes.data();
    dm.data._length = dm.data._maximum = static_cast<std::uint32_t>(depth_bytes.size());

    // A robot's order: odometry, camera info, then the two images.
    for (Status s : {put(w, odom, od, t_ns), put(w, info, ci, t_ns), put(w, color, c, t_ns),
                     put(w, depth, dm, t_ns)}) {
      if (!s) return s;
    }
    ++result.frames;
    if (turn_steps < 12) {
      ++turn_steps;
      for (int i = 0; i < 2; ++i) agent.act(sim::DiscreteAction::kTurnLeft);  // 2 x 15 deg
    } else if (agent.act(sim::DiscreteAction::kMoveForward).collided || ++straight >= 16) {
      // Blocked, or long enough straight on: 1 to 3 quarter turns (seeded), so the route
      // leaves the first room.
      straight = 0;
      const int quarters = rng.uniformInt(1, 3);
      for (int i = 0; i < 6 * quarters; ++i) agent.act(sim::DiscreteAction::kTurnLeft);
    }
  }
  if (Status s = w.close(); !s) return s;
  return result;
}

}  // namespace divnav::cli
