#include "divnav/ros2/ingest_stage.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>

#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/ros2/camera_extrinsic.hpp"
#include "divnav/ros2/output_stage.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::ros2 {

using namespace dataflow;

namespace {

Status bad(const std::string& where, const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, where + ": " + what);
}

Eigen::Matrix4d fromPose(const geometry_msgs_msg_dds__Point_& p,
                         const geometry_msgs_msg_dds__Quaternion_& q) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const Eigen::Quaterniond r(q.w, q.x, q.y, q.z);
  // A quaternion far from unit length is not a rotation: left as it is, FrameSync refuses it.
  const double n = r.norm();
  T.topLeftCorner<3, 3>() =
      std::abs(n - 1.0) < 1e-3 ? r.normalized().toRotationMatrix() : Eigen::Matrix3d::Constant(NAN);
  T(0, 3) = p.x;
  T(1, 3) = p.y;
  T(2, 3) = p.z;
  return T;
}

robot_io::ImageView viewOf(const sensor_msgs_msg_dds__Image_& m) {
  robot_io::ImageView v;
  v.stamp_ns = stampNs(m.header.stamp);
  v.width = m.width;
  v.height = m.height;
  v.step = m.step;
  v.encoding = m.encoding != nullptr ? m.encoding : "";
  v.big_endian = m.is_bigendian != 0;
  v.data = m.data._buffer;
  v.size = m.data._length;
  return v;
}

}  // namespace

Expected<IngestConfig> parseIngestConfig(graph::ConfigFields& f) {
  IngestConfig c;
  double pair_ms = 20.0, pose_ms = 100.0;
  std::uint64_t pose_buffer = 256;
  for (Status s :
       {f.get("color_topic", c.color_topic), f.get("depth_topic", c.depth_topic),
        f.get("camera_info_topic", c.camera_info_topic), f.get("pose_source", c.pose_source),
        f.get("odometry_topic", c.odometry_topic), f.get("tf_topic", c.tf_topic),
        f.get("tf_parent", c.tf_parent), f.get("tf_child", c.tf_child),
        f.get("max_pair_dt_ms", pair_ms), f.get("max_pose_dt_ms", pose_ms),
        f.get("pose_buffer", pose_buffer), f.get("publish_period_ms", c.publish_period_ms)}) {
    if (!s) return s;
  }
  if (c.pose_source != "odometry" && c.pose_source != "tf") {
    return bad(f.where(), "pose_source must be odometry or tf");
  }
  auto T_B_C = parseCameraExtrinsic(f);
  if (!T_B_C) return T_B_C.status();
  if (!(pair_ms >= 0) || !(pose_ms >= 0) || !(c.publish_period_ms >= 0) || pose_buffer < 2 ||
      pose_buffer > 100000) {
    return bad(f.where(),
               "max_pair_dt_ms, max_pose_dt_ms, publish_period_ms >= 0; pose_buffer 2..100000");
  }
  for (const std::string* t :
       {&c.color_topic, &c.depth_topic, &c.camera_info_topic, &c.odometry_topic, &c.tf_topic}) {
    if (t->empty()) return bad(f.where(), "topic names must not be empty");
  }
  c.sync.max_pair_dt_ns = static_cast<std::int64_t>(pair_ms * 1e6);
  c.sync.max_pose_dt_ns = static_cast<std::int64_t>(pose_ms * 1e6);
  c.sync.pose_buffer = static_cast<std::size_t>(pose_buffer);
  c.sync.T_B_C = *T_B_C;
  return c;
}

struct IngestStage::Readers {
  dds::Topic<sensor_msgs_msg_dds__Image_> color_topic, depth_topic;
  dds::Topic<sensor_msgs_msg_dds__CameraInfo_> info_topic;
  dds::Topic<nav_msgs_msg_dds__Odometry_> odom_topic;
  dds::Topic<tf2_msgs_msg_dds__TFMessage_> tf_topic;
  dds::Reader<sensor_msgs_msg_dds__Image_> color, depth;
  dds::Reader<sensor_msgs_msg_dds__CameraInfo_> info;
  dds::Reader<nav_msgs_msg_dds__Odometry_> odom;
  dds::Reader<tf2_msgs_msg_dds__TFMessage_> tf;
  dds::Sample<sensor_msgs_msg_dds__Image_> image;
  dds::Sample<sensor_msgs_msg_dds__CameraInfo_> camera_info;
  dds::Sample<nav_msgs_msg_dds__Odometry_> odometry;
  dds::Sample<tf2_msgs_msg_dds__TFMessage_> transforms;
};

IngestStage::IngestStage(std::string name, IngestConfig config)
    : Stage(std::move(name)), config_(std::move(config)), sync_(config_.sync) {}

IngestStage::~IngestStage() = default;

Status IngestStage::connect(Bus& bus) {
  auto obs = bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                           name(), 16);
  if (!obs) return obs.status();
  observations_ = *obs;
  return bus.advertise(poses_, topics::kPose, name());
}

Status IngestStage::useParticipant(const dds::Participant& participant) {
  participant_ = &participant;
  return Status::ok();
}

Status IngestStage::start() {
  if (participant_ == nullptr) {
    return Status(ErrorCode::kInvalidArgument,
                  "ros2_ingest reads the robot's DDS topics: the process needs DDS (dds: enabled)");
  }
  const dds::Participant& p = *participant_;
  auto r = std::make_unique<Readers>();
  // Best effort, keep last: matches the sensor-data QoS of camera drivers and reliable
  // publishers alike; only the newest samples matter.
  const dds::QosBuilder images = dds::QosBuilder().bestEffort().keepLast(4).volatileDurability();
  const dds::QosBuilder poses = dds::QosBuilder().bestEffort().keepLast(64).volatileDurability();
  auto make = [&](auto& topic, auto& reader, const std::string& ros_name,
                  const dds::QosBuilder& qos) -> Status {
    using TopicT = std::remove_reference_t<decltype(topic)>;
    using ReaderT = std::remove_reference_t<decltype(reader)>;
    auto t = TopicT::create(p, ddsTopicOf(ros_name));
    if (!t) return t.status();
    topic = std::move(*t);
    auto rd = ReaderT::create(p, topic, qos.get());
    if (!rd) return rd.status();
    reader = std::move(*rd);
    return Status::ok();
  };
  for (Status s : {make(r->color_topic, r->color, config_.color_topic, images),
                   make(r->depth_topic, r->depth, config_.depth_topic, images),
                   make(r->info_topic, r->info, config_.camera_info_topic, images),
                   config_.pose_source == "odometry"
                       ? make(r->odom_topic, r->odom, config_.odometry_topic, poses)
                       : make(r->tf_topic, r->tf, config_.tf_topic, poses)}) {
    if (!s) return s;
  }
  readers_ = std::move(r);
  spdlog::info(
      "[{}] ROS 2 in: colour {}, depth {}, camera info {}, pose {} {}", name(),
      ddsTopicOf(config_.color_topic), ddsTopicOf(config_.depth_topic),
      ddsTopicOf(config_.camera_info_topic), config_.pose_source,
      ddsTopicOf(config_.pose_source == "odometry" ? config_.odometry_topic : config_.tf_topic));
  return Status::ok();
}

void IngestStage::noteRejections(const std::string& what, const std::string& why) {
  const std::uint64_t now = sync_.counters().rejected();
  if (now > rejected_seen_) {
    // reject() counts one and logs rate-limited; the rest of a burst counted directly.
    reject(what, Status(ErrorCode::kInvalidArgument, why.empty() ? "refused" : why));
    if (now - rejected_seen_ > 1) health().addRejected(now - rejected_seen_ - 1);
    rejected_seen_ = now;
  }
}

void IngestStage::offer(bool ready, const std::string& what, const std::string& why,
                        const TickContext& ctx) {
  noteRejections(what, why);
  if (!ready) return;
  if (held_) {
    health().addDropped(1);  // replaced by a newer frame before it was due
  } else {
    held_ = observations_.loan();
    if (!held_) {
      (void)sync_.take(scratch_);
      lost("observation buffers (pool exhausted)", 1);
      return;
    }
  }
  const std::optional<std::int64_t> stamp = sync_.take(*held_);
  if (!stamp) {
    held_ = {};
    return;
  }
  held_stamp_ns_ = *stamp;
  publishHeldIfDue(ctx);
}

void IngestStage::publishHeldIfDue(const TickContext& ctx) {
  if (!held_) return;
  const std::int64_t period_ns = static_cast<std::int64_t>(config_.publish_period_ms * 1e6);
  if (last_publish_ns_ != 0 && ctx.now_ns - last_publish_ns_ < period_ns) return;
  Loan<ObservationMsg> obs = std::move(held_);
  const std::int64_t stamp_ns = held_stamp_ns_;
  if (Status s = obs->validate(); !s) {
    reject("observation", s);
    return;
  }
  // The frame's time on this host's monotonic clock (the robot stamps on its ROS clock, which
  // is CLOCK_REALTIME): its age downstream is then the camera's, not the ingest's.
  const std::int64_t age_ns = runtime::wallNowNs() - stamp_ns;
  MsgHeader h;
  h.source_seq = ++seq_;
  h.source_stamp_ns = runtime::monotonicNowNs() - std::max<std::int64_t>(0, age_ns);
  obs->header = h;
  obs->frame_id = "ros2_camera";
  const Eigen::Matrix4d T_W_C = obs->T_W_C;
  observations_.publish(std::move(obs));
  if (Loan<PoseMsg> pose = poses_.loan()) {
    pose->header = h;
    pose->T_W_C = T_W_C;
    poses_.publish(std::move(pose));
  }
  health().setLastSourceSeq(seq_);
  last_publish_ns_ = ctx.now_ns;
}

void IngestStage::tick(const TickContext& ctx) {
  if (!readers_) return;
  Readers& r = *readers_;
  dds_sample_info_t info{};
  std::string why;
  // Poses first, so that a frame that arrives with its pose in the same tick finds it.
  if (config_.pose_source == "odometry") {
    for (;;) {
      auto got = r.odom.takeNext(r.odometry, info);
      if (!got || !*got) break;
      if (!info.valid_data) continue;
      const auto& o = r.odometry.get();
      why.clear();
      offer(sync_.addPose(stampNs(o.header.stamp),
                          fromPose(o.pose.pose.position, o.pose.pose.orientation), &why),
            "odometry", why, ctx);
    }
  } else {
    for (;;) {
      auto got = r.tf.takeNext(r.transforms, info);
      if (!got || !*got) break;
      if (!info.valid_data) continue;
      const auto& m = r.transforms.get();
      for (std::uint32_t i = 0; i < m.transforms._length; ++i) {
        const auto& t = m.transforms._buffer[i];
        const char* parent = t.header.frame_id != nullptr ? t.header.frame_id : "";
        const char* child = t.child_frame_id != nullptr ? t.child_frame_id : "";
        if (config_.tf_parent != parent || config_.tf_child != child) continue;
        geometry_msgs_msg_dds__Point_ p{t.transform.translation.x, t.transform.translation.y,
                                        t.transform.translation.z};
        why.clear();
        offer(sync_.addPose(stampNs(t.header.stamp), fromPose(p, t.transform.rotation), &why), "tf",
              why, ctx);
      }
    }
  }
  for (;;) {
    auto got = r.info.takeNext(r.camera_info, info);
    if (!got || !*got) break;
    if (!info.valid_data) continue;
    const auto& c = r.camera_info.get();
    robot_io::CameraInfoView v;
    v.width = c.width;
    v.height = c.height;
    std::memcpy(v.k.data(), c.k, sizeof c.k);
    why.clear();
    offer(sync_.addCameraInfo(v, &why), "camera_info", why, ctx);
  }
  for (auto* reader : {&r.color, &r.depth}) {
    const bool color = reader == &r.color;
    for (;;) {
      auto got = reader->takeNext(r.image, info);
      if (!got || !*got) break;
      if (!info.valid_data) continue;
      why.clear();
      const robot_io::ImageView v = viewOf(r.image.get());
      offer(color ? sync_.addColor(v, &why) : sync_.addDepth(v, &why), color ? "colour" : "depth",
            why, ctx);
    }
  }
  publishHeldIfDue(ctx);
}

Status registerRos2Stages(graph::StageRegistry& registry) {
  if (Status s = registerRos2OutputStages(registry); !s) return s;
  return registry.add(
      "ros2_ingest", [](const YAML::Node& n) -> Expected<std::unique_ptr<dataflow::Stage>> {
        graph::ConfigFields f(n, "stage 'ros2_ingest'");
        std::string name = "ros2_ingest";
        if (Status s = f.get("name", name); !s) return s;
        auto c = parseIngestConfig(f);
        if (!c) return c.status();
        if (Status s = f.finish(); !s) return s;
        return std::unique_ptr<dataflow::Stage>(std::make_unique<IngestStage>(name, std::move(*c)));
      });
}

}  // namespace divnav::ros2
