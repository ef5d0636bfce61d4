#pragma once
/// @file ingest_stage.hpp
/// Stage `ros2_ingest`: a ROS 2 robot's camera and pose topics in, the pipeline's observations
/// out, with no ROS 2 bridge: it reads the robot's own DDS samples (rmw_cyclonedds puts them on
/// the wire under `rt/<topic>` with the types of idl/ros2) and hands them to robot_io::FrameSync
/// (colour + registered depth + camera info + pose, by stamp). It publishes `observation` and
/// `pose` (bridged to the rest of the graph like the simulator's), at most one frame per
/// `publish_period_ms` (the pipeline's rate). A frame that comes before its time is held and
/// sent when the period is up; a newer one replaces it (counted `dropped`, not refused), so a
/// faster camera is thinned to the newest frame per period and a stream at the pipeline's rate
/// loses none. Refused inputs are counted in the stage's health (`rejected`) and logged with their
/// reason (rate limited).
///
/// Config (every key optional):
///   color_topic: /camera/color/image_raw                      # sensor_msgs/Image rgb8|bgr8|...
///   depth_topic: /camera/aligned_depth_to_color/image_raw     # 16UC1 mm | 32FC1 m, same size
///   camera_info_topic: /camera/color/camera_info
///   pose_source: odometry | tf
///   odometry_topic: /odom                                     # nav_msgs/Odometry (base pose)
///   tf_topic: /tf, tf_parent: odom, tf_child: base_link       # one direct transform, no chain
///   camera_x_m, camera_y_m, camera_z_m, camera_qx, camera_qy, camera_qz, camera_qw
///                                # base -> camera optical frame (x right, y down, z forward)
///   max_pair_dt_ms: 20, max_pose_dt_ms: 100, pose_buffer: 256, publish_period_ms: 625
/// Readers are best-effort keep-last (they match both sensor-data and reliable publishers).

#include <memory>
#include <string>

#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/dds/participant_user.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/robot_io/frame_sync.hpp"

namespace divnav::ros2 {

struct IngestConfig {
  std::string color_topic = "/camera/color/image_raw";
  std::string depth_topic = "/camera/aligned_depth_to_color/image_raw";
  std::string camera_info_topic = "/camera/color/camera_info";
  std::string pose_source = "odometry";
  std::string odometry_topic = "/odom";
  std::string tf_topic = "/tf";
  std::string tf_parent = "odom";
  std::string tf_child = "base_link";
  robot_io::FrameSyncConfig sync;
  double publish_period_ms = 625.0;
};

/// Parses the keys above (unknown keys, a bad quaternion, a pose_source other than the two:
/// kInvalidArgument naming the key).
Expected<IngestConfig> parseIngestConfig(graph::ConfigFields& f);

class IngestStage final : public dataflow::Stage, public dds::ParticipantUser {
 public:
  IngestStage(std::string name, IngestConfig config);
  ~IngestStage() override;
  Status connect(dataflow::Bus& bus) override;
  Status useParticipant(const dds::Participant& participant) override;
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;

  const robot_io::Counters& counters() const noexcept { return sync_.counters(); }

 private:
  struct Readers;
  void offer(bool ready, const std::string& what, const std::string& why,
             const dataflow::TickContext& ctx);
  /// The held frame out, once publish_period_ms has passed since the last one.
  void publishHeldIfDue(const dataflow::TickContext& ctx);
  void noteRejections(const std::string& what, const std::string& why);

  IngestConfig config_;
  robot_io::FrameSync sync_;
  const dds::Participant* participant_ = nullptr;
  std::unique_ptr<Readers> readers_;
  dataflow::Publisher<dataflow::ObservationMsg> observations_;
  dataflow::Publisher<dataflow::PoseMsg> poses_;
  dataflow::ObservationMsg scratch_;  ///< a frame that cannot be held (pool exhausted) goes here
  /// The newest complete frame not yet published (a newer one replaces it, counted dropped):
  /// frames are thinned to the pipeline's rate without losing one of a stream at that rate.
  dataflow::Loan<dataflow::ObservationMsg> held_;
  std::int64_t held_stamp_ns_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t rejected_seen_ = 0;
  std::int64_t last_publish_ns_ = 0;
};

/// Registers `ros2_ingest`.
Status registerRos2Stages(graph::StageRegistry& registry);

}  // namespace divnav::ros2
