#include "divnav/ros2/output_stage.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "divnav/core/rigid_pose.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/ros2/camera_extrinsic.hpp"
#include "divnav/ros2/instruction_stage.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::ros2 {

using namespace dataflow;

namespace {

/// Cyclone only reads the strings of a sample it writes; every string must be non-null.
char g_empty[] = "";
char g_candidates_ns[] = "divnav_candidates";
char g_target_ns[] = "divnav_target";

constexpr std::int32_t kSphere = visualization_msgs_msg_dds__Marker_Constants_SPHERE;
constexpr std::int32_t kCylinder = visualization_msgs_msg_dds__Marker_Constants_CYLINDER;
constexpr std::int32_t kAdd = visualization_msgs_msg_dds__Marker_Constants_ADD;
constexpr std::int32_t kDeleteAll = visualization_msgs_msg_dds__Marker_Constants_DELETEALL;

/// Largest grid side accepted from a layers message or a window (as the map config's).
constexpr int kMaxGridSide = 4096;

Status bad(const std::string& where, const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, where + ": " + what);
}

geometry_msgs_msg_dds__Quaternion_ yawQuaternion(double yaw) {
  return {0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)};
}

bool finite(double x, double y) { return std::isfinite(x) && std::isfinite(y); }

void initMarker(visualization_msgs_msg_dds__Marker_& m, char* frame_id,
                const builtin_interfaces_msg_dds__Time_& stamp) {
  std::memset(&m, 0, sizeof m);
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = g_empty;
  m.texture_resource = g_empty;
  m.texture.header.frame_id = g_empty;
  m.texture.format = g_empty;
  m.text = g_empty;
  m.mesh_resource = g_empty;
  m.mesh_file.filename = g_empty;
  m.pose.orientation.w = 1.0;
}

bool holdsStill(nav::MissionState s) {
  switch (s) {
    case nav::MissionState::kValidating:
    case nav::MissionState::kFound:
    case nav::MissionState::kTerminatedNotFound:
    case nav::MissionState::kComplete:
      return true;
    default:
      return false;
  }
}

}  // namespace

std::int8_t sCombOccupancy(float s, double s_min, double s_max) noexcept {
  const double t = (static_cast<double>(s) - s_min) / (s_max - s_min);
  if (!(t > 0.0)) return 0;  // NaN too (validated windows have none)
  if (t >= 1.0) return 100;
  return static_cast<std::int8_t>(std::lround(100.0 * t));
}

Expected<OutputConfig> parseOutputConfig(graph::ConfigFields& f) {
  OutputConfig c;
  robot_io::PathFollowerConfig& p = c.follower;
  std::string base = robot_io::baseKindName(p.base), drive = "path";
  for (Status s : {f.get("frame_id", c.frame_id),
                   f.get("navigable", c.navigable_topic),
                   f.get("s_comb", c.s_comb_topic),
                   f.get("path", c.path_topic),
                   f.get("cmd_vel", c.cmd_vel_topic),
                   f.get("candidates", c.candidates_topic),
                   f.get("status", c.status_topic),
                   f.get("s_comb_min", c.s_comb_min),
                   f.get("s_comb_max", c.s_comb_max),
                   f.get("marker_scale_m", c.marker_scale_m),
                   f.get("pose_timeout_ms", c.pose_timeout_ms),
                   f.get("base", base),
                   f.get("max_linear_mps", p.max_linear_mps),
                   f.get("max_angular_radps", p.max_angular_radps),
                   f.get("max_lateral_mps", p.max_lateral_mps),
                   f.get("lookahead_m", p.lookahead_m),
                   f.get("goal_tolerance_m", p.goal_tolerance_m),
                   f.get("heading_gain", p.heading_gain),
                   f.get("rotate_in_place_rad", p.rotate_in_place_rad),
                   f.get("drive", drive),
                   f.get("forward_step_m", c.forward_step_m),
                   f.get("turn_step_deg", c.turn_step_deg)}) {
    if (!s) return s;
  }
  if (drive != "path" && drive != "actions") {
    return bad(f.where(), "drive must be path or actions, not '" + drive + "'");
  }
  c.drive_actions = drive == "actions";
  if (!(c.forward_step_m > 0.0) || !(c.turn_step_deg > 0.0)) {
    return bad(f.where(), "forward_step_m and turn_step_deg must be > 0");
  }
  if (base == "differential") {
    p.base = robot_io::BaseKind::kDifferential;
  } else if (base == "holonomic") {
    p.base = robot_io::BaseKind::kHolonomic;
  } else {
    return bad(f.where(), "base must be differential or holonomic, not '" + base + "'");
  }
  if (Status s = p.validate(); !s) return bad(f.where(), s.message());
  if (c.frame_id.empty()) return bad(f.where(), "frame_id must not be empty");
  if (!(c.s_comb_max > c.s_comb_min)) return bad(f.where(), "s_comb_max must be > s_comb_min");
  if (!(c.marker_scale_m > 0.0)) return bad(f.where(), "marker_scale_m must be > 0");
  if (!(c.pose_timeout_ms > 0.0)) return bad(f.where(), "pose_timeout_ms must be > 0");
  auto T_B_C = parseCameraExtrinsic(f);
  if (!T_B_C) return T_B_C.status();
  c.T_B_C = *T_B_C;
  return c;
}

struct OutputStage::Writers {
  dds::Topic<nav_msgs_msg_dds__OccupancyGrid_> grid_topic, s_comb_topic;
  dds::Topic<nav_msgs_msg_dds__Path_> path_topic;
  dds::Topic<geometry_msgs_msg_dds__Twist_> twist_topic;
  dds::Topic<visualization_msgs_msg_dds__MarkerArray_> markers_topic;
  dds::Topic<std_msgs_msg_dds__String_> status_topic;
  dds::Writer<nav_msgs_msg_dds__OccupancyGrid_> navigable, s_comb;
  dds::Writer<nav_msgs_msg_dds__Path_> path;
  dds::Writer<geometry_msgs_msg_dds__Twist_> cmd_vel;
  dds::Writer<visualization_msgs_msg_dds__MarkerArray_> candidates;
  dds::Writer<std_msgs_msg_dds__String_> status;
};

/// What the stage keeps between ticks: the newest inputs, and the samples it writes (their
/// sequences lent from the vectors here, reused tick after tick).
struct OutputStage::Buffers {
  builtin_interfaces_msg_dds__Time_ stamp{};
  // Exploration layers: the grid and the observed layer of the newest valid message.
  int size_x = 0, size_y = 0;
  double cell_m = 0.0;
  std::vector<std::uint8_t> observed;
  bool layers_new = false;
  std::vector<std::int8_t> navigable_data;
  // S_comb of the newest query, dense, and which cells a window has covered.
  int s_size_x = 0, s_size_y = 0;
  std::uint64_t s_query = 0;
  std::vector<float> s_comb;
  std::vector<std::uint8_t> covered;
  bool s_any = false, s_new = false;
  std::vector<std::int8_t> s_comb_data;
  nav_msgs_msg_dds__OccupancyGrid_ grid{};
  // Path.
  std::vector<nav::Waypoint> waypoints;
  std::uint64_t path_query = 0;
  bool have_path = false, path_new = false;
  std::vector<geometry_msgs_msg_dds__PoseStamped_> poses;
  nav_msgs_msg_dds__Path_ path{};
  // Pose of the base.
  nav::Pose2D base;
  bool have_pose = false;
  std::int64_t pose_at_ns = 0;
  geometry_msgs_msg_dds__Twist_ twist{};
  // Candidates.
  std::vector<nav::NavCandidate> candidates;
  int chosen = -1;
  bool candidates_new = false;
  std::vector<visualization_msgs_msg_dds__Marker_> markers;
  visualization_msgs_msg_dds__MarkerArray_ marker_array{};
  // Mission status.
  bool have_status = false, status_new = false;
  std::uint64_t status_query = 0;
  bool hold = false;
  std::string json;
  std_msgs_msg_dds__String_ text{};
};

OutputStage::OutputStage(std::string name, OutputConfig config)
    : Stage(std::move(name)), config_(std::move(config)), buf_(std::make_unique<Buffers>()) {
  // Camera -> base, the inverse of the configured extrinsic: once, not per pose.
  const Eigen::Matrix4d& T_B_C = config_.T_B_C;
  T_C_B_.topLeftCorner<3, 3>() = T_B_C.topLeftCorner<3, 3>().transpose();
  T_C_B_.topRightCorner<3, 1>() = -T_C_B_.topLeftCorner<3, 3>() * T_B_C.topRightCorner<3, 1>();
}

OutputStage::~OutputStage() = default;

Status OutputStage::connect(Bus& bus) {
  const OutputConfig& c = config_;
  const bool follower = !c.cmd_vel_topic.empty();
  if (!c.navigable_topic.empty() || !c.s_comb_topic.empty()) {
    if (Status s = bus.subscribe(layers_in_, topics::kLayers, Delivery::kLatest); !s) return s;
  }
  if (!c.s_comb_topic.empty()) {
    if (Status s = bus.subscribe(combined_in_, topics::kCombined, Delivery::kQueue); !s) return s;
  }
  if (!c.path_topic.empty() || follower) {
    if (Status s = bus.subscribe(path_in_, topics::kPath, Delivery::kLatest); !s) return s;
  }
  if (!c.candidates_topic.empty()) {
    if (Status s = bus.subscribe(candidates_in_, topics::kCandidates, Delivery::kLatest); !s) {
      return s;
    }
  }
  if (!c.status_topic.empty() || follower) {
    if (Status s = bus.subscribe(status_in_, topics::kMissionStatus, Delivery::kLatest); !s) {
      return s;
    }
  }
  if (follower) {
    if (Status s = bus.subscribe(pose_in_, topics::kPose, Delivery::kLatest); !s) return s;
  }
  if (follower && c.drive_actions) {
    if (Status s = bus.subscribe(action_in_, topics::kAction, Delivery::kLatest); !s) return s;
  }
  return Status::ok();
}

Status OutputStage::useParticipant(const dds::Participant& participant) {
  participant_ = &participant;
  return Status::ok();
}

Status OutputStage::start() {
  if (participant_ == nullptr) {
    return Status(ErrorCode::kInvalidArgument,
                  "ros2_out writes ROS 2 topics over DDS: the process needs DDS (dds: enabled)");
  }
  const dds::Participant& p = *participant_;
  auto w = std::make_unique<Writers>();
  // Short blocking bound: a slow reader must not hold up the tick (a failed write is counted).
  const dds::QosBuilder latched = dds::QosBuilder().reliable(20).keepLast(1).transientLocal(1);
  const dds::QosBuilder stream = dds::QosBuilder().reliable(20).keepLast(1).volatileDurability();
  auto make = [&](auto& topic, auto& writer, const std::string& ros_name,
                  const dds::QosBuilder& qos) -> Status {
    if (ros_name.empty()) return Status::ok();
    using TopicT = std::remove_reference_t<decltype(topic)>;
    using WriterT = std::remove_reference_t<decltype(writer)>;
    auto t = TopicT::create(p, ddsTopicOf(ros_name));
    if (!t) return t.status();
    topic = std::move(*t);
    auto wr = WriterT::create(p, topic, qos.get());
    if (!wr) return wr.status();
    writer = std::move(*wr);
    return Status::ok();
  };
  const OutputConfig& c = config_;
  for (Status s : {make(w->grid_topic, w->navigable, c.navigable_topic, latched),
                   make(w->s_comb_topic, w->s_comb, c.s_comb_topic, latched),
                   make(w->path_topic, w->path, c.path_topic, latched),
                   make(w->twist_topic, w->cmd_vel, c.cmd_vel_topic, stream),
                   make(w->markers_topic, w->candidates, c.candidates_topic, latched),
                   make(w->status_topic, w->status, c.status_topic, stream)}) {
    if (!s) return s;
  }
  writers_ = std::move(w);
  auto shown = [](const std::string& t) { return t.empty() ? std::string("off") : ddsTopicOf(t); };
  spdlog::info(
      "[{}] ROS 2 out (frame {}): navigable {}, s_comb {}, path {}, cmd_vel {} ({} base), "
      "candidates {}, status {}",
      name(), c.frame_id, shown(c.navigable_topic), shown(c.s_comb_topic), shown(c.path_topic),
      shown(c.cmd_vel_topic), robot_io::baseKindName(c.follower.base), shown(c.candidates_topic),
      shown(c.status_topic));
  return Status::ok();
}

template <typename W, typename T>
void OutputStage::write(const W& writer, const T& sample, const char* what) {
  if (Status s = writer.write(sample); !s) {
    lost(std::string(what) + " (write: " + s.message() + ")", 1);
  }
}

void OutputStage::takeLayers() {
  MessageRef<LayersMsg> m = layers_in_.take();
  if (!m) return;
  const ExplorationLayers& l = m->layers;
  const bool sized =
      l.size_x > 0 && l.size_y > 0 && l.size_x <= kMaxGridSide && l.size_y <= kMaxGridSide;
  const std::size_t n = sized ? static_cast<std::size_t>(l.size_x) * l.size_y : 0;
  if (!sized || l.navigable.size() != n || l.observed.size() != n) {
    reject("exploration layers", Status(ErrorCode::kSizeMismatch,
                                        "navigable/observed do not hold size_x * size_y cells"));
    return;
  }
  if (!std::isfinite(m->cell_size_m) || !(m->cell_size_m > 0.0)) {
    reject("exploration layers", Status(ErrorCode::kInvalidArgument, "cell_size_m must be > 0"));
    return;
  }
  Buffers& b = *buf_;
  b.size_x = l.size_x;
  b.size_y = l.size_y;
  b.cell_m = m->cell_size_m;
  b.observed.assign(l.observed.begin(), l.observed.end());
  b.layers_new = true;
  if (!config_.navigable_topic.empty()) {
    b.navigable_data.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      b.navigable_data[i] = l.navigable[i] == 0 ? 100 : (l.observed[i] == 0 ? -1 : 0);
    }
  }
}

void OutputStage::takeWindows() {
  Buffers& b = *buf_;
  const std::uint64_t lost_before = combined_in_.dropped();
  while (MessageRef<MapWindowMsg> w = combined_in_.take()) {
    if (Status s = w->validate(); !s) {
      reject("combined-map window", s);
      continue;
    }
    if (w->layers != 1 || w->grid_size_x > kMaxGridSide || w->grid_size_y > kMaxGridSide) {
      reject("combined-map window",
             Status(ErrorCode::kSizeMismatch, "S_comb has one layer on a grid up to 4096 a side"));
      continue;
    }
    if (b.s_any && w->query_id < b.s_query) continue;  // an older query's
    if (!b.s_any || w->query_id != b.s_query || w->grid_size_x != b.s_size_x ||
        w->grid_size_y != b.s_size_y) {
      const std::size_t n = static_cast<std::size_t>(w->grid_size_x) * w->grid_size_y;
      b.s_size_x = w->grid_size_x;
      b.s_size_y = w->grid_size_y;
      b.s_query = w->query_id;
      b.s_comb.assign(n, 0.0f);
      b.covered.assign(n, 0);
      b.s_any = true;
    }
    applyWindow(*w, b.s_comb);
    const CellWindow& cw = w->window;
    for (int iy = cw.y_begin; iy < cw.y_begin + cw.size_y; ++iy) {
      std::uint8_t* row = b.covered.data() + static_cast<std::size_t>(iy) * b.s_size_x;
      std::fill(row + cw.x_begin, row + cw.x_begin + cw.size_x, std::uint8_t{1});
    }
    b.s_new = true;
  }
  lost("combined-map windows", combined_in_.dropped() - lost_before);
}

void OutputStage::takePath() {
  MessageRef<PathMsg> m = path_in_.take();
  if (!m) return;
  for (const nav::Waypoint& w : m->waypoints) {
    if (!finite(w.x_m, w.y_m)) {
      reject("path", Status(ErrorCode::kNonFinite, "a waypoint is not finite"));
      return;
    }
  }
  Buffers& b = *buf_;
  b.waypoints.assign(m->waypoints.begin(), m->waypoints.end());
  b.path_query = m->query_id;
  b.have_path = true;
  b.path_new = true;
}

void OutputStage::takePose(std::int64_t now_ns) {
  MessageRef<PoseMsg> m = pose_in_.take();
  if (!m) return;
  if (Status s = m->validate(); !s) {
    reject("pose", s);
    return;
  }
  // T_W_B = T_W_C T_C_B; the base's x axis gives its yaw.
  const Eigen::Matrix4d T_W_B = m->T_W_C * T_C_B_;
  Buffers& b = *buf_;
  b.base = {T_W_B(0, 3), T_W_B(1, 3), std::atan2(T_W_B(1, 0), T_W_B(0, 0))};
  b.have_pose = true;
  b.pose_at_ns = now_ns;
}

void OutputStage::takeAction(std::int64_t now_ns) {
  MessageRef<ActionMsg> m = action_in_.take();
  if (!m || m->action_id <= action_id_) return;
  action_id_ = m->action_id;
  const robot_io::PathFollowerConfig& lim = config_.follower;
  robot_io::VelocityCommand cmd;
  double duration_s = 0.0;
  switch (m->kind) {
    case ActionKind::kStop:
      break;
    case ActionKind::kMoveForward:
      cmd.vx_mps = lim.max_linear_mps;
      duration_s = config_.forward_step_m / lim.max_linear_mps;
      break;
    case ActionKind::kTurnLeft:
    case ActionKind::kTurnRight:
      cmd.wz_radps = (m->kind == ActionKind::kTurnLeft ? 1.0 : -1.0) * lim.max_angular_radps;
      duration_s = config_.turn_step_deg * M_PI / 180.0 / lim.max_angular_radps;
      break;
    case ActionKind::kVelocity:
      if (!finite(m->linear_mps, m->angular_radps) || !std::isfinite(m->duration_s) ||
          m->duration_s < 0.0 || std::abs(m->linear_mps) > lim.max_linear_mps ||
          std::abs(m->angular_radps) > lim.max_angular_radps) {
        reject("action", Status(ErrorCode::kInvalidArgument,
                                "a velocity action outside the limits or not finite"));
        return;
      }
      cmd.vx_mps = m->linear_mps;
      cmd.wz_radps = m->angular_radps;
      duration_s = m->duration_s;
      break;
  }
  action_command_ = cmd;
  action_until_ns_ = now_ns + static_cast<std::int64_t>(duration_s * 1e9);
  have_action_ = true;
}

void OutputStage::takeCandidates() {
  MessageRef<CandidatesMsg> m = candidates_in_.take();
  if (!m) return;
  for (const nav::NavCandidate& c : m->items) {
    if (!finite(c.x_m, c.y_m) || !std::isfinite(c.score)) {
      reject("candidates", Status(ErrorCode::kNonFinite, "a candidate is not finite"));
      return;
    }
  }
  if (m->chosen_index < -1 || m->chosen_index >= static_cast<int>(m->items.size())) {
    reject("candidates", Status(ErrorCode::kOutOfRange, "chosen_index outside the candidates"));
    return;
  }
  Buffers& b = *buf_;
  b.candidates.assign(m->items.begin(), m->items.end());
  b.chosen = m->chosen_index;
  b.candidates_new = true;
}

void OutputStage::takeStatus() {
  MessageRef<MissionStatusMsg> m = status_in_.take();
  if (!m) return;
  Buffers& b = *buf_;
  b.have_status = true;
  b.status_query = m->query_id;
  b.hold = m->finished || holdsStill(m->state);
  if (config_.status_topic.empty()) return;
  nlohmann::json j;
  j["query_id"] = m->query_id;
  j["target_index"] = m->target_index;
  j["target_count"] = m->target_count;
  j["instruction"] = m->instruction;
  j["state"] = nav::missionStateName(m->state);
  j["step"] = m->step;
  j["distance_to_goal_m"] = m->distance_to_goal_m;
  j["found"] = m->found;
  j["finished"] = m->finished;
  j["checked_resets"] = m->checked_resets;
  j["validations"] = m->validations;
  j["rejections"] = m->rejections;
  j["approach_timeouts"] = m->approach_timeouts;
  j["termination"] = nav::terminationReasonName(m->termination);
  if (!m->termination_detail.empty()) j["termination_detail"] = m->termination_detail;
  j["source_seq"] = m->header.source_seq;
  // The instruction is untrusted text: invalid UTF-8 is replaced, never thrown on.
  b.json = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  b.status_new = true;
}

void OutputStage::publishGrid(int size_x, int size_y, std::vector<std::int8_t>& data,
                              const dds::Writer<nav_msgs_msg_dds__OccupancyGrid_>& writer,
                              const char* what) {
  Buffers& b = *buf_;
  nav_msgs_msg_dds__OccupancyGrid_& g = b.grid;
  g.info.width = static_cast<std::uint32_t>(size_x);
  g.info.height = static_cast<std::uint32_t>(size_y);
  g.info.resolution = static_cast<float>(b.cell_m);
  // The map's origin: the world origin at the grid's centre (docs/conventions.md).
  g.info.origin.position.x = -(size_x / 2) * b.cell_m;
  g.info.origin.position.y = -(size_y / 2) * b.cell_m;
  dds::lend(g.data, data);
  write(writer, g, what);
}

void OutputStage::publishNavigable() {
  Buffers& b = *buf_;
  publishGrid(b.size_x, b.size_y, b.navigable_data, writers_->navigable, "navigable grid");
}

void OutputStage::publishSComb() {
  Buffers& b = *buf_;
  const std::size_t n = b.s_comb.size();
  b.s_comb_data.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    b.s_comb_data[i] = b.covered[i] == 0 || b.observed[i] == 0
                           ? std::int8_t{-1}
                           : sCombOccupancy(b.s_comb[i], config_.s_comb_min, config_.s_comb_max);
  }
  publishGrid(b.s_size_x, b.s_size_y, b.s_comb_data, writers_->s_comb, "S_comb grid");
}

void OutputStage::publishPath() {
  Buffers& b = *buf_;
  const std::size_t n = b.waypoints.size();
  b.poses.resize(n);
  double yaw = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i + 1 < n) {
      const double dx = b.waypoints[i + 1].x_m - b.waypoints[i].x_m;
      const double dy = b.waypoints[i + 1].y_m - b.waypoints[i].y_m;
      if (dx != 0.0 || dy != 0.0) yaw = std::atan2(dy, dx);
    }
    geometry_msgs_msg_dds__PoseStamped_& p = b.poses[i];
    p.header = b.path.header;
    p.pose.position = {b.waypoints[i].x_m, b.waypoints[i].y_m, 0.0};
    p.pose.orientation = yawQuaternion(yaw);
  }
  dds::lend(b.path.poses, b.poses);
  write(writers_->path, b.path, "path");
}

void OutputStage::publishCommand(std::int64_t now_ns) {
  Buffers& b = *buf_;
  const auto timeout_ns = static_cast<std::int64_t>(config_.pose_timeout_ms * 1e6);
  const bool old_query = b.have_status && b.status_query > b.path_query;
  const bool pose_fresh = b.have_pose && now_ns - b.pose_at_ns <= timeout_ns;
  if (config_.drive_actions) {
    command_ =
        pose_fresh && now_ns < action_until_ns_ ? action_command_ : robot_io::VelocityCommand{};
  } else if (pose_fresh && !b.hold && !old_query) {
    command_ = robot_io::followPath(config_.follower, b.base, b.waypoints);
  } else {
    command_ = robot_io::VelocityCommand{};
  }
  b.twist.linear = {command_.vx_mps, command_.vy_mps, 0.0};
  b.twist.angular = {0.0, 0.0, command_.wz_radps};
  write(writers_->cmd_vel, b.twist, "cmd_vel");
}

void OutputStage::publishCandidates() {
  Buffers& b = *buf_;
  char* frame = const_cast<char*>(config_.frame_id.c_str());
  const std::size_t n = b.candidates.size();
  const bool target = b.chosen >= 0;
  b.markers.resize(1 + n + (target ? 1 : 0));
  initMarker(b.markers[0], frame, b.stamp);
  b.markers[0].action = kDeleteAll;
  float lo = 0.0f, hi = 0.0f;
  for (std::size_t i = 0; i < n; ++i) {
    lo = i == 0 ? b.candidates[i].score : std::min(lo, b.candidates[i].score);
    hi = i == 0 ? b.candidates[i].score : std::max(hi, b.candidates[i].score);
  }
  const double s = config_.marker_scale_m;
  for (std::size_t i = 0; i < n; ++i) {
    const nav::NavCandidate& c = b.candidates[i];
    visualization_msgs_msg_dds__Marker_& m = b.markers[1 + i];
    initMarker(m, frame, b.stamp);
    m.ns = g_candidates_ns;
    m.id = static_cast<std::int32_t>(i);
    m.type = kSphere;
    m.action = kAdd;
    m.pose.position = {c.x_m, c.y_m, 0.0};
    m.scale = {s, s, s};
    const float t = hi > lo ? (c.score - lo) / (hi - lo) : 1.0f;
    m.color = {t, 0.0f, 1.0f - t, 1.0f};
  }
  if (target) {
    const nav::NavCandidate& c = b.candidates[static_cast<std::size_t>(b.chosen)];
    visualization_msgs_msg_dds__Marker_& m = b.markers.back();
    initMarker(m, frame, b.stamp);
    m.ns = g_target_ns;
    m.type = kCylinder;
    m.action = kAdd;
    m.pose.position = {c.x_m, c.y_m, s};
    m.scale = {s, s, 2.0 * s};
    m.color = {0.0f, 1.0f, 0.0f, 1.0f};
  }
  dds::lend(b.marker_array.markers, b.markers);
  write(writers_->candidates, b.marker_array, "candidate markers");
}

void OutputStage::publishStatus() {
  Buffers& b = *buf_;
  b.text.data = b.json.data();
  write(writers_->status, b.text, "status");
}

void OutputStage::tick(const TickContext& ctx) {
  if (!writers_) return;
  Buffers& b = *buf_;
  const OutputConfig& c = config_;
  b.stamp = rosTime(runtime::wallNowNs());
  char* frame = const_cast<char*>(c.frame_id.c_str());
  b.grid.header = {b.stamp, frame};
  b.grid.info.map_load_time = b.stamp;
  b.grid.info.origin.orientation.w = 1.0;
  b.path.header = {b.stamp, frame};

  if (layers_in_) takeLayers();
  if (combined_in_) takeWindows();
  if (path_in_) takePath();
  if (candidates_in_) takeCandidates();
  if (status_in_) takeStatus();
  if (pose_in_) takePose(ctx.now_ns);
  if (action_in_) takeAction(ctx.now_ns);

  if (b.layers_new && !c.navigable_topic.empty()) publishNavigable();
  // S_comb again when new windows or layers (unknown cells, the cell size) came.
  const bool same_grid = b.s_any && b.size_x == b.s_size_x && b.size_y == b.s_size_y;
  if ((b.s_new || b.layers_new) && same_grid && !c.s_comb_topic.empty()) {
    publishSComb();
    b.s_new = false;
  }
  b.layers_new = false;
  if (b.path_new && !c.path_topic.empty()) publishPath();
  b.path_new = false;
  if (b.candidates_new) publishCandidates();
  b.candidates_new = false;
  if (b.status_new) publishStatus();
  b.status_new = false;
  if (!c.cmd_vel_topic.empty() && (c.drive_actions ? have_action_ : b.have_path)) {
    publishCommand(ctx.now_ns);
  }
}

Status registerRos2OutputStages(graph::StageRegistry& registry) {
  if (Status s = registerRos2InstructionStage(registry); !s) return s;
  return registry.add(
      "ros2_out", [](const YAML::Node& n) -> Expected<std::unique_ptr<dataflow::Stage>> {
        graph::ConfigFields f(n, "stage 'ros2_out'");
        std::string name = "ros2_out";
        if (Status s = f.get("name", name); !s) return s;
        auto c = parseOutputConfig(f);
        if (!c) return c.status();
        if (Status s = f.finish(); !s) return s;
        return std::unique_ptr<dataflow::Stage>(std::make_unique<OutputStage>(name, std::move(*c)));
      });
}

}  // namespace divnav::ros2
