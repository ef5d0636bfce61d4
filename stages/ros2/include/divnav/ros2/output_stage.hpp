#pragma once
/// @file output_stage.hpp
/// Stage `ros2_out`: the pipeline's products out to a ROS 2 robot and its tools (rviz, Foxglove,
/// a twist mux), as the DDS samples rmw_cyclonedds reads (`rt/<topic>`, the types of idl/ros2).
/// It subscribes locally to exploration_layers, combined_map (S_comb windows), path, candidates,
/// mission_status and pose, and publishes, when a new input arrived (cmd_vel: every tick):
///   navigable   nav_msgs/OccupancyGrid         0 navigable and observed, 100 not navigable (the
///                                              dilated obstacles), -1 never observed
///   s_comb      nav_msgs/OccupancyGrid         S_comb mapped linearly from [s_comb_min,
///                                              s_comb_max] to 0..100 (clamped); -1 where no
///                                              window of the current query covered the cell yet
///                                              or the layers say it was never observed. Needs
///                                              layers of the same grid first (the cell size).
///   path        nav_msgs/Path                  one PoseStamped per waypoint (z 0, facing the
///                                              next waypoint; the last keeps the last heading)
///   cmd_vel     geometry_msgs/Twist            robot_io::followPath on the base pose (T_W_C
///                                              times the inverse base->camera extrinsic) and the
///                                              newest path; zero when the pose is older than
///                                              pose_timeout_ms or invalid, when the mission holds
///                                              still (finished, validating, found, given up,
///                                              complete) or the path is of an older query. Only
///                                              once a path arrived.
///   candidates  visualization_msgs/MarkerArray DELETEALL, then one SPHERE per candidate (ns
///                                              divnav_candidates, id = index, blue -> red by score
///                                              within the set, all red if equal), then the chosen
///                                              candidate as a green CYLINDER (ns divnav_target)
///   status      std_msgs/String                the mission status as JSON
/// Grids: the cells of docs/conventions.md, data row-major by iy (ROS's row = y), origin
/// (-size_x/2 * cell, -size_y/2 * cell), identity orientation. Headers: frame_id, stamp
/// CLOCK_REALTIME at the tick (ROS time). Writers: reliable, keep-last 1; transient-local for the
/// grids, the path and the markers (late joiners get the last one, as from a map server),
/// volatile for cmd_vel and status. A malformed input (sizes that disagree, a non-finite value)
/// is refused, counted in the stage's health (`rejected`) and publishes nothing.
///
/// Config (every key optional; a topic "" turns that output off, `cmd_vel: ""` the follower):
///   frame_id: odom
///   navigable: /divnav/navigable, s_comb: /divnav/s_comb, path: /divnav/path,
///   cmd_vel: /cmd_vel, candidates: /divnav/candidates, status: /divnav/status
///   s_comb_min: 0, s_comb_max: 1, marker_scale_m: 0.3, pose_timeout_ms: 1000
///   base: differential | holonomic, max_linear_mps: 0.5, max_angular_radps: 1.0,
///   max_lateral_mps: 0.3, lookahead_m: 0.6, goal_tolerance_m: 0.2, heading_gain: 1.5,
///   rotate_in_place_rad: 0.785             (robot_io/path_follower.hpp)
///   camera_x_m, camera_y_m, camera_z_m, camera_qx, camera_qy, camera_qz, camera_qw
///                                # base -> camera optical frame, as ros2_ingest's
///   drive: path | actions        # what cmd_vel executes: path (above) or the mission's discrete
///                                # actions, each as a velocity for its duration: forward
///                                # forward_step_m (0.25) at max_linear_mps, a turn
///                                # turn_step_deg (15) at max_angular_radps (left positive), a
///                                # velocity action as given; zero after it, and zero when the
///                                # pose is older than pose_timeout_ms (the mission's own steps,
///                                # looking around and facing an object included, as the
///                                # simulator executes them)

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "divnav/dataflow/action_msg.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/layers_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/mission_status_msg.hpp"
#include "divnav/dataflow/path_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/dds/participant_user.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/robot_io/path_follower.hpp"
#include "divnav/ros2/ros2_types.hpp"

namespace divnav::ros2 {

struct OutputConfig {
  std::string frame_id = "odom";
  std::string navigable_topic = "/divnav/navigable";
  std::string s_comb_topic = "/divnav/s_comb";
  std::string path_topic = "/divnav/path";
  std::string cmd_vel_topic = "/cmd_vel";
  std::string candidates_topic = "/divnav/candidates";
  std::string status_topic = "/divnav/status";
  double s_comb_min = 0.0;
  double s_comb_max = 1.0;
  double marker_scale_m = 0.3;
  double pose_timeout_ms = 1000.0;
  robot_io::PathFollowerConfig follower;
  Eigen::Matrix4d T_B_C = Eigen::Matrix4d::Identity();  ///< base -> camera
  bool drive_actions = false;                           ///< drive: actions
  double forward_step_m = 0.25;
  double turn_step_deg = 15.0;
};

/// Parses the keys above (unknown keys, a bad base, limits or quaternion, s_comb_max <=
/// s_comb_min: kInvalidArgument naming the key).
Expected<OutputConfig> parseOutputConfig(graph::ConfigFields& f);

/// The ROS 2 occupancy value of S_comb value `s` (0..100, clamped).
std::int8_t sCombOccupancy(float s, double s_min, double s_max) noexcept;

class OutputStage final : public dataflow::Stage, public dds::ParticipantUser {
 public:
  OutputStage(std::string name, OutputConfig config);
  ~OutputStage() override;
  Status connect(dataflow::Bus& bus) override;
  Status useParticipant(const dds::Participant& participant) override;
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;

  const OutputConfig& config() const noexcept { return config_; }
  /// The last command sent on cmd_vel (zero before the first).
  const robot_io::VelocityCommand& lastCommand() const noexcept { return command_; }

 private:
  struct Writers;
  struct Buffers;
  void takeLayers();
  void takeWindows();
  void takePath();
  void takePose(std::int64_t now_ns);
  /// drive: actions: the newest action becomes the command until its duration is over.
  void takeAction(std::int64_t now_ns);
  void takeCandidates();
  void takeStatus();
  void publishNavigable();
  void publishSComb();
  /// One OccupancyGrid (size, the map's cell and origin) with `data` lent to the sample.
  void publishGrid(int size_x, int size_y, std::vector<std::int8_t>& data,
                   const dds::Writer<nav_msgs_msg_dds__OccupancyGrid_>& writer, const char* what);
  void publishPath();
  void publishCommand(std::int64_t now_ns);
  void publishCandidates();
  void publishStatus();
  template <typename W, typename T>
  void write(const W& writer, const T& sample, const char* what);

  OutputConfig config_;
  Eigen::Matrix4d T_C_B_ = Eigen::Matrix4d::Identity();  ///< inverse of config_.T_B_C
  const dds::Participant* participant_ = nullptr;
  std::unique_ptr<Writers> writers_;
  std::unique_ptr<Buffers> buf_;
  dataflow::Subscription<dataflow::LayersMsg> layers_in_;
  dataflow::Subscription<dataflow::MapWindowMsg> combined_in_;
  dataflow::Subscription<dataflow::PathMsg> path_in_;
  dataflow::Subscription<dataflow::CandidatesMsg> candidates_in_;
  dataflow::Subscription<dataflow::MissionStatusMsg> status_in_;
  dataflow::Subscription<dataflow::PoseMsg> pose_in_;
  dataflow::Subscription<dataflow::ActionMsg> action_in_;  ///< drive: actions
  robot_io::VelocityCommand command_;
  robot_io::VelocityCommand action_command_;  ///< drive: actions: the newest action's
  std::int64_t action_until_ns_ = 0;
  std::uint64_t action_id_ = 0;
  bool have_action_ = false;
};

/// Registers `ros2_out` and `ros2_instructions` (instruction_stage.hpp).
Status registerRos2OutputStages(graph::StageRegistry& registry);

}  // namespace divnav::ros2
