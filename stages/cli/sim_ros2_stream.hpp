#pragma once
// `divnav sim-ros2`: SIMULATION ONLY. A camera stream of the built-in simulated house written as
// a ROS 2 robot's bag would hold it (MCAP, ros2 profile, cdr + ros2msg schemas): colour
// (sensor_msgs/Image rgb8), registered depth (32FC1 metres), CameraInfo and the base's odometry
// (nav_msgs/Odometry), so the ROS 2 side of the pipeline (ros2_ingest) can be run on a known
// scene with `divnav replay --restamp`. The robot walks a fixed route: a turn on the spot, then
// straight ahead until blocked (or for 16 steps), then one to three quarter turns (seeded).
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/mcap/mcap_writer.hpp"

namespace divnav::cli {

struct SimRos2StreamOptions {
  std::uint64_t seed = 2;  ///< The house (generateScene) and its episodes' start pose.
  std::string scene_path;  ///< A scene file instead of the seed's house.
  int frames = 24;
  int image_px = 128;  ///< Square images.
  double hfov_deg = 79.0;
  double period_s = 0.625;  ///< Between frames (stamps and log times).
  std::string out_path;
  mcap::Compression compression = mcap::Compression::kZstd;
  std::string color_topic = "/camera/color/image_raw";
  std::string depth_topic = "/camera/aligned_depth_to_color/image_raw";
  std::string camera_info_topic = "/camera/color/camera_info";
  std::string odometry_topic = "/odom";
};

struct SimRos2StreamResult {
  int frames = 0;
  /// base_link -> camera optical frame (the ros2_ingest camera_* keys).
  Eigen::Vector3d camera_t_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond camera_q = Eigen::Quaterniond::Identity();
  std::int64_t first_stamp_ns = 0;  ///< CLOCK_REALTIME of the first frame.
};

/// Writes the stream. `participant` only gives the CDR serialiser its topics (nothing is sent).
Expected<SimRos2StreamResult> writeSimRos2Stream(const dds::Participant& participant,
                                                 const SimRos2StreamOptions& options);

}  // namespace divnav::cli
