#pragma once
/// @file frame_sync.hpp
/// A robot's camera streams into one observation (dataflow/observation_msg.hpp): a colour image
/// and a depth image of the same stamp, the camera's intrinsics, and the camera pose at that stamp
/// from odometry (the base pose, times a fixed base->camera extrinsic) or from a transform stream.
/// No DDS here: the ROS 2 ingest (stages/ros2) hands the received samples over as views.
///
/// Pairing: the newest colour and the newest depth image are kept; when one arrives whose stamp
/// is within max_pair_dt of the other's, they make a frame. Pose: the two buffered poses around
/// the frame's stamp, interpolated (position linearly, rotation by slerp), if one of them is within
/// max_pose_dt of it; a frame newer than every pose waits (one frame) for the pose that brackets
/// it. Every input that is refused, and every frame that is dropped, is counted by its reason
/// (Counters) and changes nothing else.
///
/// Encodings: colour rgb8, bgr8, rgba8, bgra8; depth 16UC1 / mono16 (millimetres) and 32FC1
/// (metres); depth 0, NaN, negative or infinite = no reading (0 in the observation). Depth must be
/// registered to the colour image (same size; e.g. realsense's aligned_depth_to_color).
/// Stamps are nanoseconds of the robot's clock (ROS time: CLOCK_REALTIME on a ROS 2 robot).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/status.hpp"
#include "divnav/dataflow/observation_msg.hpp"

namespace divnav::robot_io {

/// A received image (sensor_msgs/Image), not owned.
struct ImageView {
  std::int64_t stamp_ns = 0;
  std::uint32_t width = 0, height = 0, step = 0;
  std::string_view encoding;
  bool big_endian = false;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// A received camera model (sensor_msgs/CameraInfo): size and K, row-major 3x3.
struct CameraInfoView {
  std::uint32_t width = 0, height = 0;
  std::array<double, 9> k{};
};

struct FrameSyncConfig {
  std::int64_t max_pair_dt_ns = 20'000'000;   ///< colour <-> depth stamp difference
  std::int64_t max_pose_dt_ns = 100'000'000;  ///< frame <-> nearest bracketing pose
  std::size_t pose_buffer = 256;              ///< poses kept (odometry at 50 Hz: 5 s)
  /// Base -> camera (optical frame: x right, y down, z forward); identity when the pose stream
  /// is already the camera's.
  Eigen::Matrix4d T_B_C = Eigen::Matrix4d::Identity();
};

struct Counters {
  std::uint64_t frames = 0;                ///< observations made
  std::uint64_t unsupported_encoding = 0;  ///< an image in an encoding listed above it is not
  std::uint64_t bad_image = 0;             ///< step or data size that does not fit width x height
  std::uint64_t size_mismatch = 0;         ///< colour, depth and camera info not the same size
  std::uint64_t bad_camera_info = 0;       ///< non-finite or non-positive focal length, zero size
  std::uint64_t no_camera_info = 0;        ///< a frame before any camera info
  std::uint64_t unpaired = 0;      ///< an image replaced before a partner within max_pair_dt
  std::uint64_t bad_pose = 0;      ///< a non-finite or non-rigid pose, or one out of order
  std::uint64_t pose_too_old = 0;  ///< the frame is older than every buffered pose
  std::uint64_t pose_too_far = 0;  ///< the bracketing poses are both over max_pose_dt away
  std::uint64_t pose_missing = 0;  ///< a frame waiting for its pose replaced by a newer one
  std::uint64_t not_taken = 0;     ///< a ready frame replaced before take()
  std::uint64_t rejected() const noexcept {
    return unsupported_encoding + bad_image + size_mismatch + bad_camera_info + no_camera_info +
           unpaired + bad_pose + pose_too_old + pose_too_far + pose_missing + not_taken;
  }
};

class FrameSync {
 public:
  explicit FrameSync(FrameSyncConfig config);

  /// Each add* returns true when a frame is ready (then take() it), false otherwise; a refused
  /// input is counted and leaves the state as it was. `why` (may be null) gets the reason.
  bool addColor(const ImageView& image, std::string* why = nullptr);
  bool addDepth(const ImageView& image, std::string* why = nullptr);
  /// The newest camera info replaces the previous one (refused: counted, previous kept).
  bool addCameraInfo(const CameraInfoView& info, std::string* why = nullptr);
  /// T_W_B: the base (or camera, with T_B_C identity) in the world/odom frame at stamp_ns.
  bool addPose(std::int64_t stamp_ns, const Eigen::Matrix4d& T_W_B, std::string* why = nullptr);

  /// Writes the ready frame into `out` (its vectors resized: no allocation once they have grown
  /// to the frame size) and returns its stamp; nullopt if no frame is ready.
  std::optional<std::int64_t> take(dataflow::ObservationMsg& out);

  const Counters& counters() const noexcept { return counters_; }

 private:
  struct Held {
    bool valid = false;
    std::int64_t stamp_ns = 0;
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  ///< packed rgb8 (colour)
    std::vector<float> depth_m;     ///< metres, 0 = no reading (depth)
  };
  struct Pose {
    std::int64_t stamp_ns = 0;
    Eigen::Vector3d t;
    Eigen::Quaterniond q;
  };
  bool tryPair(std::string* why);
  /// The pose at `t` (1: found, 0: wait for a newer pose, -1: refused, counted).
  int poseAt(std::int64_t t, Eigen::Matrix4d& out, std::string* why);

  FrameSyncConfig config_;
  Counters counters_;
  Held color_, depth_;
  std::optional<CameraInfoView> info_;
  std::vector<Pose> poses_;  ///< ring, oldest first once full (size pose_buffer)
  std::size_t pose_head_ = 0;
  bool pending_ = false;  ///< a pair waits for its pose (color_/depth_ hold it)
  bool ready_ = false;
  std::int64_t ready_stamp_ = 0;
  Eigen::Matrix4d ready_T_W_C_ = Eigen::Matrix4d::Identity();
};

}  // namespace divnav::robot_io
