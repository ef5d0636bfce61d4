#include "divnav/graph/mission_stage.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "divnav/core/rigid_pose.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/graph/stage_registry.hpp"

namespace divnav::graph {

using namespace dataflow;

const char* missionMethodName(MissionMethod method) noexcept {
  switch (method) {
    case MissionMethod::kDivNav:
      return "divnav";
    case MissionMethod::kOneMap:
      return "onemap";
  }
  return "unknown";
}

std::optional<MissionMethod> missionMethodFromName(std::string_view name) noexcept {
  if (name == "divnav") return MissionMethod::kDivNav;
  if (name == "onemap") return MissionMethod::kOneMap;
  return std::nullopt;
}

Status MissionStageConfig::validate() const {
  if (instructions.empty() || instructions.size() > 16) {
    return {ErrorCode::kInvalidArgument, "mission: 1..16 instructions required"};
  }
  for (const auto& i : instructions) {
    if (i.empty()) return {ErrorCode::kInvalidArgument, "mission: empty instruction"};
  }
  if (Status s = mission.validate(); !s) return s;
  if (Status s = planner.validate(); !s) return s;
  if (Status s = follower.validate(); !s) return s;
  if (!(consensus_top_percent > 0.0 && consensus_top_percent <= 100.0)) {
    return {ErrorCode::kInvalidArgument, "mission: consensus_top_percent must be in (0, 100]"};
  }
  if (look_around_turns < 0) {
    return {ErrorCode::kInvalidArgument, "mission: look_around_turns must be >= 0"};
  }

  if (!(object_snap_radius_m >= 0.0) || !(object_reach_m > 0.0) ||
      !(face_tolerance_deg > 0.0 && face_tolerance_deg < 180.0) || !(box_half_size_m > 0.0)) {
    return {ErrorCode::kInvalidArgument,
            "mission: object_snap_radius_m >= 0, object_reach_m > 0, face_tolerance_deg in "
            "(0, 180), box_half_size_m > 0"};
  }
  return Status::ok();
}

namespace {

nav::PlannerConfig objectPlannerConfig(const MissionStageConfig& c) {
  nav::PlannerConfig p = c.planner;
  p.snap_radius_m = std::max(p.snap_radius_m, c.object_snap_radius_m);
  return p;
}

nav::Pose2D poseOf(const ObservationMsg& o) {
  return {o.T_W_C(0, 3), o.T_W_C(1, 3), opticalAxisYaw(o.T_W_C)};
}

}  // namespace

MissionStage::MissionStage(std::string name, const MissionStageConfig& config)
    : Stage(std::move(name)),
      config_(config),
      machine_(config.mission),
      consensus_(config.consensus_top_percent,
                 static_cast<std::size_t>(config.map.grid.cellCount())) {
  path_.cells.reserve(4096);
  waypoints_.reserve(4096);
}

Status MissionStage::connect(Bus& bus) {
  if (Status s = config_.validate(); !s) return s;
  if (Status s = planner_.setConfig(objectPlannerConfig(config_)); !s) return s;
  if (Status s = follower_.setConfig(config_.follower); !s) return s;
  auto q =
      bus.subscribe<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, Delivery::kLatest);
  if (!q) return q.status();
  query_in_ = *q;
  auto c = bus.subscribe<CandidatesMsg>(topics::kCandidates.name, topics::kCandidates.kind,
                                        Delivery::kLatest);
  if (!c) return c.status();
  candidates_in_ = *c;
  auto l = bus.subscribe<LayersMsg>(topics::kLayers.name, topics::kLayers.kind, Delivery::kLatest);
  if (!l) return l.status();
  layers_in_ = *l;
  auto w =
      bus.subscribe<MapWindowMsg>(topics::kCombined.name, topics::kCombined.kind, Delivery::kQueue);
  if (!w) return w.status();
  combined_in_ = *w;
  auto d = bus.subscribe<DetectionsMsg>(topics::kDetections.name, topics::kDetections.kind,
                                        Delivery::kLatest);
  if (!d) return d.status();
  detections_in_ = *d;
  auto o = bus.subscribe<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                         Delivery::kLatest);
  if (!o) return o.status();
  observation_in_ = *o;
  auto v = bus.subscribe<ValidationResultMsg>(topics::kValidationResult.name,
                                              topics::kValidationResult.kind, Delivery::kQueue);
  if (!v) return v.status();
  verdict_in_ = *v;
  auto i = bus.advertise<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                         name(), 8);
  if (!i) return i.status();
  instruction_out_ = *i;
  auto a = bus.advertise<ActionMsg>(topics::kAction.name, topics::kAction.kind, name());
  if (!a) return a.status();
  action_out_ = *a;
  auto r = bus.advertise<ValidationRequestMsg>(topics::kValidationRequest.name,
                                               topics::kValidationRequest.kind, name(), 8);
  if (!r) return r.status();
  validation_out_ = *r;
  auto p = bus.advertise<PathMsg>(topics::kPath.name, topics::kPath.kind, name(), 8);
  if (!p) return p.status();
  path_out_ = *p;
  auto st = bus.advertise<MissionStatusMsg>(topics::kMissionStatus.name,
                                            topics::kMissionStatus.kind, name());
  if (!st) return st.status();
  status_out_ = *st;
  return Status::ok();
}

Status MissionStage::start() {
  if (Status s = config_.validate(); !s) return s;
  if (Status s = machine_.begin(static_cast<int>(config_.instructions.size())); !s) return s;
  started_ = true;
  startTarget(0);
  return Status::ok();
}

void MissionStage::sendInstruction(const std::string& text) {
  Loan<InstructionMsg> m = instruction_out_.loan();
  ++query_id_;
  if (!m) {
    lost("instruction (pool exhausted)", 1);
    return;
  }
  m->query_id = query_id_;
  m->text = text;
  m->scope = config_.method == MissionMethod::kOneMap ? QueryScope::kPrimary : config_.query_scope;
  instruction_out_.publish(std::move(m));
}

void MissionStage::startTarget(int index) {
  target_index_ = index;
  instruction_ = config_.instructions[static_cast<std::size_t>(index)];
  query_ready_ = false;
  s_comb_complete_ = false;
  consensus_dirty_ = false;
  candidates_ = {};
  detections_ = {};
  rejected_.clear();
  visited_.clear();
  checked_resets_ = 0;
  look_turns_ = 0;
  creep_steps_ = 0;
  verdict_.reset();
  request_open_ = false;
  awaiting_verdict_ = false;
  held_.frame.reset();
  s_comb_seq_ = 0;
  approach_blocked_ = false;
  planned_goal_.reset();
  follower_.clearPath();
  sendInstruction(instruction_);
  spdlog::info("{}: target {}/{} \"{}\" (query {}, method {})", name(), index + 1,
               config_.instructions.size(), instruction_, query_id_,
               missionMethodName(config_.method));
}

bool MissionStage::nearRejected(double x_m, double y_m) const noexcept {
  for (const Rejected& r : rejected_) {
    if (nav::distanceM(x_m, y_m, r.place.x_m, r.place.y_m) <= r.radius_m) return true;
  }
  return false;
}

bool MissionStage::excluded(double x_m, double y_m) const noexcept {
  if (nearRejected(x_m, y_m)) return true;
  for (const nav::Waypoint& v : visited_) {
    if (nav::distanceM(x_m, y_m, v.x_m, v.y_m) <= 0.5) return true;
  }
  return false;
}

void MissionStage::drainInputs() {
  const GridGeometry& g = config_.map.grid;
  // Query set: the answer to the instruction just sent.
  if (auto q = query_in_.take()) {
    const Status valid = q->validate();
    if (valid) query_set_seen_ = std::max(query_set_seen_, q->query_id);
    if (!valid) {
      reject("query set", valid);
    } else if (q->query_id == query_id_ && !query_ready_) {
      decomposition_ = q->decomposition;
      query_ready_ = true;
    }
  }
  // S_comb windows of the current query (from its first full window on).
  const std::uint64_t lost_before = combined_in_.dropped();
  while (auto w = combined_in_.take()) {
    if (Status s = w->validate();
        !s || w->layers != 1 || w->grid_size_x != g.size_x || w->grid_size_y != g.size_y) {
      reject("combined-map window", s ? Status(ErrorCode::kSizeMismatch, "another grid") : s);
      continue;
    }
    // Products of the current query are kept even if they came before its query set did (over
    // DDS the query set and the first products travel different paths).
    if (w->query_id != query_id_) continue;
    if (!s_comb_complete_) {
      if (!w->full) continue;
      s_comb_complete_ = true;
    }
    applyWindow(*w, s_comb_);
    s_comb_seq_ = std::max(s_comb_seq_, w->header.source_seq);
    consensus_dirty_ = true;
  }
  lost("combined-map windows", combined_in_.dropped() - lost_before);
  if (auto l = layers_in_.take()) {
    const auto n = static_cast<std::size_t>(g.cellCount());
    if (l->layers.size_x != g.size_x || l->layers.size_y != g.size_y ||
        l->layers.navigable.size() != n || l->layers.occupied.size() != n ||
        l->layers.observed.size() != n) {
      reject("exploration layers", Status(ErrorCode::kSizeMismatch, "another grid"));
    } else {
      layers_ = std::move(l);
      ++map_seq_;
      consensus_dirty_ = true;
      if (Status b = setPlannerMap(); !b) {
        reject("exploration layers (planner)", b);
      } else {
        have_map_ = true;
      }
    }
  }
  if (auto c = candidates_in_.take()) {
    if (c->query_id == query_id_) candidates_ = std::move(c);
  }
  if (auto d = detections_in_.take()) {
    if (d->query_id == query_id_) detections_ = std::move(d);
  }
  while (auto v = verdict_in_.take()) {
    if (v->query_id != query_id_) continue;  // stale: another query
    verdict_ = nav::ValidationVerdict{static_cast<std::uint32_t>(v->request_id), v->confirmed()};
    if (static_cast<std::uint32_t>(v->request_id) == request_id_) awaiting_verdict_ = false;
    spdlog::info("{}: validation {} of \"{}\": {} ({})", name(), v->request_id, instruction_,
                 v->confirmed() ? "confirmed" : "rejected", v->reason);
  }
}

Status MissionStage::setPlannerMap() {
  const GridGeometry& g = config_.map.grid;
  const auto& L = layers_->layers;
  if (artificial_obstacles_.empty()) return planner_.setMap(g, L.navigable, L.occupied);
  // Cells the agent was stuck in front of are obstacles (dilated by the navigable kernel's
  // half-width, as the update stage dilates the occupied layer).
  navigable_.assign(L.navigable.begin(), L.navigable.end());
  occupied_.assign(L.occupied.begin(), L.occupied.end());
  const int r = navigableKernelCells(config_.map.agent_radius_m, g.cell_size_m) / 2;
  for (const CellIndex& c : artificial_obstacles_) {
    occupied_[static_cast<std::size_t>(g.linear(c))] = 1;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const CellIndex d{c.ix + dx, c.iy + dy};
        if (g.contains(d)) navigable_[static_cast<std::size_t>(g.linear(d))] = 0;
      }
    }
  }
  return planner_.setMap(g, navigable_, occupied_);
}

void MissionStage::noteStuck() {
  // OneMap (navigator add_data): the same cell and heading for more than 5 steps while following
  // a path means something the map does not show blocks the way: mark the cell ahead as an
  // obstacle and plan around it. Here: forward actions that did not move the agent.
  const bool same = std::abs(pose_.x_m - last_pose_.x_m) < 0.01 &&
                    std::abs(pose_.y_m - last_pose_.y_m) < 0.01 &&
                    std::abs(nav::wrapAngleRad(pose_.yaw_rad - last_pose_.yaw_rad)) < 1e-3;
  stuck_steps_ = same && last_action_ == ActionKind::kMoveForward ? stuck_steps_ + 1 : 0;
  last_pose_ = pose_;
  if (stuck_steps_ <= 5 || !layers_) return;
  stuck_steps_ = 0;
  const GridGeometry& g = config_.map.grid;
  // Two cells ahead: the dilation then blocks the way forward, not the agent's own cell.
  const double ahead_m = 2.0 * g.cell_size_m;
  const auto cell = g.cellAt(pose_.x_m + ahead_m * std::cos(pose_.yaw_rad),
                             pose_.y_m + ahead_m * std::sin(pose_.yaw_rad));
  if (!cell || artificial_obstacles_.size() >= kMaxArtificialObstacles) return;
  artificial_obstacles_.push_back(*cell);
  spdlog::info("{}: stuck at ({:.2f}, {:.2f}): obstacle added ahead ({} so far)", name(), pose_.x_m,
               pose_.y_m, artificial_obstacles_.size());
  if (setPlannerMap()) ++map_seq_;  // replan on the changed map
}

void MissionStage::publishAction(ActionKind kind, const MsgHeader& h) {
  last_action_ = kind;
  Loan<ActionMsg> a = action_out_.loan();
  if (!a) {
    lost("action (pool exhausted)", 1);
    return;
  }
  a->header = h;
  a->header.query_epoch = query_id_;  // the query in force for the frame this action leads to
  a->header.search_epoch = checked_resets_;  // and the search within it (C resets)
  a->action_id = ++action_id_;
  a->kind = kind;
  action_out_.publish(std::move(a));
}

void MissionStage::publishStatus(const MsgHeader& h, nav::MissionState state, double distance,
                                 nav::TerminationReason termination) {
  Loan<MissionStatusMsg> m = status_out_.loan();
  if (!m) {
    lost("mission status (pool exhausted)", 1);
    return;
  }
  m->header = h;
  m->query_id = query_id_;
  m->target_index = target_index_;
  m->target_count = static_cast<int>(config_.instructions.size());
  m->instruction = instruction_;
  m->state = state;
  m->step = static_cast<std::uint64_t>(std::max(0, machine_.stepsInQuery()));
  m->distance_to_goal_m = distance;
  m->found = found_;
  m->finished = finished_;
  m->checked_resets = checked_resets_;
  m->validations = validations_sent_;
  m->rejections = rejections_;
  m->approach_timeouts = static_cast<std::uint32_t>(machine_.approachTimeouts());
  m->termination = termination;
  status_out_.publish(std::move(m));
}

void MissionStage::publishPath(const MsgHeader& h, const std::optional<nav::Waypoint>& goal,
                               bool is_object, const nav::PlanResult* plan) {
  Loan<PathMsg> m = path_out_.loan();
  if (!m) return;  // display only
  m->header = h;
  m->query_id = query_id_;
  m->has_goal = goal.has_value();
  m->goal_is_object = is_object;
  if (goal) m->goal = *goal;
  m->waypoints.clear();
  m->cost = 0.0;
  m->length_m = 0.0;
  m->plan_error = nav::PlanError::kNone;
  if (plan != nullptr) {
    m->plan_error = plan->error;
    if (plan->ok()) {
      m->waypoints = waypoints_;
      m->cost = path_.cost;
      m->length_m = path_.length_m;
    }
  }
  path_out_.publish(std::move(m));
}

std::optional<ActionKind> MissionStage::turnToFace(const nav::Waypoint& p) const {
  const double err =
      nav::wrapAngleRad(std::atan2(p.y_m - pose_.y_m, p.x_m - pose_.x_m) - pose_.yaw_rad);
  const double half_turn = 0.5 * config_.follower.turn_step_deg * M_PI / 180.0;
  if (err > half_turn) return ActionKind::kTurnLeft;
  if (err < -half_turn) return ActionKind::kTurnRight;
  return std::nullopt;
}

ActionKind MissionStage::followTo(const nav::Waypoint& goal, bool is_object, const MsgHeader& h,
                                  bool& blocked, bool& arrived) {
  blocked = false;
  arrived = false;
  noteStuck();
  const double moved_m =
      planned_goal_ ? nav::distanceM(goal.x_m, goal.y_m, planned_goal_->x_m, planned_goal_->y_m)
                    : std::numeric_limits<double>::infinity();
  const bool new_goal = !planned_goal_ || planned_is_object_ != is_object || moved_m > 0.05;
  // A refined object position (newer sighting, a few cm to decimetres) is the same object: the
  // look-around count at an unreachable path end goes on, or it would never run out.
  const bool other_goal = new_goal && (!is_object || moved_m > 0.5);
  if (other_goal) {
    look_turns_ = 0;
    creep_steps_ = 0;
  }
  nav::PlanResult plan;
  if (new_goal || planned_map_seq_ != map_seq_ || !follower_.hasPath()) {
    nav::AStarPlanner& p = planner_;
    // An object may be seen across space not yet mapped as navigable: head for the reachable
    // cell nearest to it and replan as the map grows.
    plan = is_object ? p.planWorldTowards(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m, path_)
                     : p.planWorld(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m, path_);
    planned_goal_ = goal;
    planned_is_object_ = is_object;
    planned_map_seq_ = map_seq_;
    if (plan.ok()) {
      const bool had_end = !waypoints_.empty();
      const double old_gap_m =
          had_end ? nav::distanceM(waypoints_.back().x_m, waypoints_.back().y_m, goal.x_m, goal.y_m)
                  : 0.0;
      nav::pathToWaypoints(p.grid(), path_, waypoints_);
      const double gap_m =
          nav::distanceM(waypoints_.back().x_m, waypoints_.back().y_m, goal.x_m, goal.y_m);
      if (is_object && !other_goal && had_end && gap_m < old_gap_m - 0.1) {
        look_turns_ = 0;  // the map opened a way closer to the object: look around there again
      }
      if (Status s = follower_.setPath(waypoints_); !s) {
        follower_.clearPath();
        blocked = true;
      }
    } else {
      follower_.clearPath();
      blocked = true;
      if (++plan_failures_ <= 5 || plan_failures_ % 50 == 0) {
        spdlog::info("{}: no path from ({:.2f}, {:.2f}) to the {} at ({:.2f}, {:.2f}): {} (#{})",
                     name(), pose_.x_m, pose_.y_m, is_object ? "object" : "search goal", goal.x_m,
                     goal.y_m, nav::planErrorName(plan.error), plan_failures_);
      }
    }
    publishPath(h, goal, is_object, &plan);
  }
  if (!follower_.hasPath()) {
    blocked = true;
    return ActionKind::kTurnLeft;  // look around: the map may open a way
  }
  if (is_object && !waypoints_.empty()) {
    // At the end of the path to the object: arrived if the end is close enough to the object,
    // else the object cannot be approached (blocked).
    const nav::Waypoint& end = waypoints_.back();
    const double to_end = nav::distanceM(pose_.x_m, pose_.y_m, end.x_m, end.y_m);
    const double end_to_object = nav::distanceM(end.x_m, end.y_m, goal.x_m, goal.y_m);
    if (to_end <= 0.2) {
      // Arrived only when the agent itself is within reach (the success radius): the path end
      // may be within reach while the agent stopped up to 0.2 m short of it, which made FOUNDs
      // land 0.5-0.7 m from the object.
      arrived = nav::distanceM(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m) <= config_.object_reach_m;
      if (arrived) return ActionKind::kStop;
      if (end_to_object <= config_.object_reach_m && creep_steps_ < kMaxCreepSteps) {
        ++creep_steps_;  // face the object and step towards it (bounded: it may be blocked)
        return turnToFace(goal).value_or(ActionKind::kMoveForward);
      }
      // As close as the map allows for now: look around so the map can grow towards the object
      // (each new map replans); blocked after a full look-around without a better path end.
      if (++look_turns_ > config_.look_around_turns) {
        blocked = true;
        return ActionKind::kStop;
      }
      return ActionKind::kTurnLeft;
    }
  }
  auto act = follower_.nextAction(pose_);
  if (!act) return ActionKind::kStop;
  switch (*act) {
    case nav::FollowerAction::kForward:
      return ActionKind::kMoveForward;
    case nav::FollowerAction::kTurnLeft:
      return ActionKind::kTurnLeft;
    case nav::FollowerAction::kTurnRight:
      return ActionKind::kTurnRight;
    case nav::FollowerAction::kStop:
      break;
  }
  if (is_object && !waypoints_.empty()) {
    // Within the follower's tolerance of the path end but not yet at it: creep to the end.
    return turnToFace(waypoints_.back()).value_or(ActionKind::kMoveForward);
  }
  // A search goal reached: face the goal point first (a cluster's peak may lie on the furniture
  // beside the path end), then look around, then move on.
  if (look_turns_ == 0 && nav::distanceM(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m) > 0.25) {
    if (auto turn = turnToFace(goal)) return *turn;
  }
  if (++look_turns_ >= config_.look_around_turns) {
    visited_.push_back(goal);
    look_turns_ = 0;
    planned_goal_.reset();
  }
  return ActionKind::kTurnLeft;
}

const DetectionItem* MissionStage::targetDetection(const ObservationMsg& obs) const {
  if (!detections_ || detections_->header.source_seq != obs.header.source_seq) return nullptr;
  const DetectionItem* best = nullptr;
  double best_d = 0.75;
  for (const DetectionItem& d : detections_->items) {
    if (!d.has_position) continue;
    const double dist = nav::distanceM(d.position_W[0], d.position_W[1], target_.x_m, target_.y_m);
    if (dist <= best_d) {
      best_d = dist;
      best = &d;
    }
  }
  return best;
}

void MissionStage::sendValidation(const ObservationMsg& obs) {
  Loan<ValidationRequestMsg> r = validation_out_.loan();
  if (!r) {
    lost("validation request (pool exhausted)", 1);
    return;
  }
  r->header = obs.header;
  r->request_id = request_id_;
  r->query_id = query_id_;
  r->instruction = instruction_;
  r->decomposition = decomposition_;
  r->width_px = obs.width_px;
  r->height_px = obs.height_px;
  r->rgb = obs.rgb;
  r->labels = obs.labels;
  r->candidate_W[0] = target_.x_m;
  r->candidate_W[1] = target_.y_m;
  r->candidate_W[2] = target_z_;
  // The box: this frame's detection nearest to the target if one is close, else the latest frame
  // with such a detection, else the projection of a cube around the target point.
  bool have_box = false;
  if (const DetectionItem* d = targetDetection(obs)) {
    r->box = d->detection.box;
    have_box = true;
  } else if (held_.frame) {
    const ObservationMsg& f = *held_.frame;
    r->header = f.header;
    r->width_px = f.width_px;
    r->height_px = f.height_px;
    r->rgb = f.rgb;
    r->labels = f.labels;
    r->box = held_.box;
    have_box = true;
  }
  if (!have_box) {
    Eigen::Matrix4d T_C_W = Eigen::Matrix4d::Identity();  // rigid inverse
    T_C_W.block<3, 3>(0, 0) = obs.T_W_C.block<3, 3>(0, 0).transpose();
    T_C_W.block<3, 1>(0, 3) = -T_C_W.block<3, 3>(0, 0) * obs.T_W_C.block<3, 1>(0, 3);
    const CameraIntrinsics& K = obs.intrinsics;
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    bool any = false;
    const double hs = config_.box_half_size_m;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector4d p_W(target_.x_m + ((k & 1) ? hs : -hs),
                                target_.y_m + ((k & 2) ? hs : -hs),
                                target_z_ + ((k & 4) ? hs : -hs), 1.0);
      const Eigen::Vector4d p_C = T_C_W * p_W;
      if (p_C.z() <= 0.05) continue;
      const double u = K.fx_px * p_C.x() / p_C.z() + K.cx_px;
      const double v = K.fy_px * p_C.y() / p_C.z() + K.cy_px;
      u0 = std::min(u0, u);
      v0 = std::min(v0, v);
      u1 = std::max(u1, u);
      v1 = std::max(v1, v);
      any = true;
    }
    PixelBox b;
    if (any) {
      b.x_min_px = std::clamp(static_cast<int>(std::floor(u0)), 0, obs.width_px - 1);
      b.y_min_px = std::clamp(static_cast<int>(std::floor(v0)), 0, obs.height_px - 1);
      b.x_max_px = std::clamp(static_cast<int>(std::ceil(u1)) + 1, b.x_min_px + 1, obs.width_px);
      b.y_max_px = std::clamp(static_cast<int>(std::ceil(v1)) + 1, b.y_min_px + 1, obs.height_px);
    } else {
      b = {0, 0, obs.width_px, obs.height_px};
    }
    r->box = b;
  }
  validation_out_.publish(std::move(r));
  ++validations_sent_;
  awaiting_verdict_ = true;
}

void MissionStage::onObservation(const MessageRef<ObservationMsg>& ref) {
  const ObservationMsg& obs = *ref;
  const MsgHeader& h = obs.header;
  ++global_step_;
  if (finished_) {
    publishAction(ActionKind::kStop, h);
    publishStatus(h, nav::MissionState::kComplete, -1.0);
    return;
  }
  if (next_pending_) {
    next_pending_ = false;
    if (Status s = machine_.nextQuery(); !s || machine_.state() == nav::MissionState::kComplete) {
      finished_ = true;
      publishAction(ActionKind::kStop, h);
      publishStatus(h, nav::MissionState::kComplete, -1.0);
      return;
    }
    startTarget(machine_.queryIndex());
  }
  if (!query_ready_ || !candidates_ || !have_map_ || !s_comb_complete_) {
    // Waiting for the decomposition and the first map products of this query: look around.
    publishAction(query_ready_ ? ActionKind::kTurnLeft : ActionKind::kStop, h);
    publishStatus(h, nav::MissionState::kWaiting, -1.0);
    return;
  }
  if (consensus_dirty_ && layers_) {
    if (Status s = consensus_.update(s_comb_, layers_->layers.observed); !s) {
      reject("consensus input", s);
    }
    consensus_dirty_ = false;
  }
  // Detections of the primary target, projected into the map.
  const GridGeometry& g = config_.map.grid;
  map_detections_.clear();
  detection_z_.clear();
  if (detections_ && detections_->header.source_seq == h.source_seq) {
    for (const DetectionItem& d : detections_->items) {
      if (!d.has_position || !std::isfinite(d.position_W[0]) || !std::isfinite(d.position_W[1])) {
        continue;
      }
      auto cell = g.cellAt(d.position_W[0], d.position_W[1]);
      if (!cell) continue;
      nav::MapDetection md;
      md.cell = *cell;
      md.x_m = d.position_W[0];
      md.y_m = d.position_W[1];
      md.detector_score = d.detection.score;
      md.s_comb = s_comb_[static_cast<std::size_t>(g.linear(*cell))];
      map_detections_.push_back(md);
      detection_z_.push_back(d.position_W[2]);
    }
  }
  // Eligible candidates: the select stage's, minus those at rejected places.
  int eligible = 0;
  const auto& items = candidates_->items;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!excluded(items[i].x_m, items[i].y_m)) ++eligible;
  }
  const nav::MissionState before = machine_.state();
  nav::MissionInput in;
  in.pose = pose_;
  in.candidate_count = eligible;
  in.detections = map_detections_;
  in.consensus_threshold = consensus_.threshold();
  in.approach_blocked = approach_blocked_ && before == nav::MissionState::kApproaching;
  in.arrived = arrived_ && before == nav::MissionState::kApproaching;
  const DetectionItem* sighting =
      before == nav::MissionState::kApproaching ? targetDetection(obs) : nullptr;
  if (sighting != nullptr) {
    in.refined_target = nav::Waypoint{sighting->position_W[0], sighting->position_W[1]};
  }
  in.verdict = verdict_;
  verdict_.reset();
  auto out = machine_.step(in);
  if (!out) {
    reject("mission step input", out.status());
    publishAction(ActionKind::kStop, h);
    return;
  }
  approach_blocked_ = false;
  arrived_ = false;
  if (before == nav::MissionState::kSearching && out->state != nav::MissionState::kSearching &&
      out->has_target) {
    target_ = out->target;
    for (std::size_t i = 0; i < map_detections_.size(); ++i) {
      if (map_detections_[i].x_m == target_.x_m && map_detections_[i].y_m == target_.y_m) {
        target_z_ = detection_z_[i];
      }
    }
    spdlog::info("{}: \"{}\": detection at ({:.2f}, {:.2f}) passed the consensus filter", name(),
                 instruction_, target_.x_m, target_.y_m);
  } else if (sighting != nullptr && out->has_target) {
    target_ = out->target;  // refined by the newer sighting
    target_z_ = sighting->position_W[2];
  }
  if (out->has_target && (out->state == nav::MissionState::kApproaching ||
                          out->state == nav::MissionState::kValidating)) {
    if (const DetectionItem* d = targetDetection(obs)) {
      held_.frame = ref.share();
      held_.box = d->detection.box;
    }
  } else {
    held_.frame.reset();
  }
  if (out->no_goal_reset) {
    // No goal left (OneMap): the map owner resets C when the status shows the count grow, and
    // the search goals reached so far are open again. Rejected places stay rejected.
    ++checked_resets_;
    visited_.clear();
    planned_goal_.reset();
    spdlog::info("{}: \"{}\": no candidate left, searched map C reset ({})", name(), instruction_,
                 checked_resets_);
  }
  if (out->mark_searched) {
    rejected_.push_back({out->searched_place, std::max(out->searched_radius_m, 0.5)});
    ++rejections_;
    planned_goal_.reset();
  }
  if (out->request_validation) {
    request_id_ = out->validation_request_id;
    if (config_.method == MissionMethod::kOneMap || !config_.validation) {
      verdict_ = nav::ValidationVerdict{request_id_, true};  // no validation: FOUND on consensus
    } else {
      request_open_ = true;
    }
  }
  // The search goal, after this step's rejection (if any).
  int best = -1;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (excluded(items[i].x_m, items[i].y_m)) continue;
    if (best < 0 || items[i].score > items[static_cast<std::size_t>(best)].score) {
      best = static_cast<int>(i);
    }
  }
  std::optional<nav::Waypoint> search_goal;
  const int chosen = candidates_->chosen_index;
  spdlog::debug(
      "{}: frame {} pose ({:.3f}, {:.3f}, {:.3f}) state {} candidates {} (frame {}) chosen {}",
      name(), h.source_seq, pose_.x_m, pose_.y_m, pose_.yaw_rad, nav::missionStateName(out->state),
      items.size(), candidates_->header.source_seq, chosen);
  if (chosen >= 0 && static_cast<std::size_t>(chosen) < items.size() &&
      !excluded(items[static_cast<std::size_t>(chosen)].x_m,
                items[static_cast<std::size_t>(chosen)].y_m)) {
    search_goal = nav::Waypoint{items[static_cast<std::size_t>(chosen)].x_m,
                                items[static_cast<std::size_t>(chosen)].y_m};
  } else if (best >= 0) {
    search_goal = nav::Waypoint{items[static_cast<std::size_t>(best)].x_m,
                                items[static_cast<std::size_t>(best)].y_m};
  }

  double distance = -1.0;
  ActionKind action = ActionKind::kStop;
  switch (out->state) {
    case nav::MissionState::kFound:
      ++found_;
      next_pending_ = true;
      distance = nav::distanceM(pose_.x_m, pose_.y_m, target_.x_m, target_.y_m);
      spdlog::info("{}: FOUND \"{}\" at ({:.2f}, {:.2f}) after {} steps", name(), instruction_,
                   pose_.x_m, pose_.y_m, machine_.stepsInQuery());
      break;
    case nav::MissionState::kTerminatedNotFound:
      spdlog::info("{}: gave up on \"{}\" ({}) after {} steps", name(), instruction_,
                   nav::terminationReasonName(out->termination), machine_.stepsInQuery());
      if (config_.mission.continue_after_not_found) {
        next_pending_ = true;
      } else {
        finished_ = true;
      }
      break;
    case nav::MissionState::kValidating: {
      distance = nav::distanceM(pose_.x_m, pose_.y_m, target_.x_m, target_.y_m);
      const double err = nav::wrapAngleRad(
          std::atan2(target_.y_m - pose_.y_m, target_.x_m - pose_.x_m) - pose_.yaw_rad);
      const double tol = config_.face_tolerance_deg * M_PI / 180.0;
      if (request_open_ && std::abs(err) > tol) {
        action = err > 0 ? ActionKind::kTurnLeft : ActionKind::kTurnRight;
      } else if (request_open_) {
        sendValidation(obs);
        request_open_ = false;
      }
      break;
    }
    case nav::MissionState::kApproaching: {
      distance = nav::distanceM(pose_.x_m, pose_.y_m, target_.x_m, target_.y_m);
      bool blocked = false, arrived = false;
      action = followTo(target_, true, h, blocked, arrived);
      if (blocked) {
        spdlog::info("{}: \"{}\": cannot get within {:.1f} m of ({:.2f}, {:.2f}); place marked",
                     name(), instruction_, config_.object_reach_m, target_.x_m, target_.y_m);
      }
      approach_blocked_ = blocked;
      arrived_ = arrived;
      break;
    }
    case nav::MissionState::kSearching: {
      if (search_goal) {
        distance = nav::distanceM(pose_.x_m, pose_.y_m, search_goal->x_m, search_goal->y_m);
        bool blocked = false, arrived = false;
        action = followTo(*search_goal, false, h, blocked, arrived);
      } else {
        action = ActionKind::kTurnLeft;  // no candidate this step: look around
      }
      break;
    }
    default:
      break;
  }
  publishAction(action, h);
  publishStatus(h, out->state, distance,
                out->state == nav::MissionState::kTerminatedNotFound
                    ? out->termination
                    : nav::TerminationReason::kNone);
}

bool MissionStage::inputsReadyFor(const MsgHeader& frame) const noexcept {
  // The answer to the query in force for the frame (lockstep has it in the same step).
  if (frame.query_epoch > query_set_seen_) return false;
  // Waiting for the decomposition, or done: nothing of the frame is used. (A frame on which the
  // next target starts still waits for its products: in lockstep they are computed before the
  // next instruction goes out.)
  if (!query_ready_ || finished_) return true;
  const std::uint64_t seq = frame.source_seq;
  if (awaiting_verdict_) return false;
  return candidates_ && candidates_->header.source_seq >= seq && layers_ &&
         layers_->header.source_seq >= seq && s_comb_seq_ >= seq && detections_ &&
         detections_->header.source_seq >= seq;
}

void MissionStage::tick(const TickContext& ctx) {
  if (!started_) return;
  drainInputs();
  if (auto o = observation_in_.take()) {
    if (Status s = validateRigidTransform(o->T_W_C); !s) {
      reject("observation pose", s);
    } else if (o->header.source_seq != 0 && o->header.source_seq <= last_acted_seq_) {
      // A frame already acted on, delivered again (a late joiner's history): one action per
      // frame.
    } else {
      // A newer frame replaces one still waiting for its products (the robot has moved on).
      pending_obs_ = std::move(o);
      pending_since_ns_ = ctx.now_ns;
    }
  }
  if (!pending_obs_) return;
  bool stale = false;
  if (releasedByInput() && !inputsReadyFor(pending_obs_->header)) {
    if (ctx.now_ns - pending_since_ns_ < maxWaitNs()) return;  // not yet: wait for the frame
    stale = true;
  }
  MessageRef<ObservationMsg> obs = std::move(pending_obs_);
  last_acted_seq_ = obs->header.source_seq;
  pose_ = poseOf(*obs);
  health().setLastSourceSeq(obs->header.source_seq);
  (void)noteInputAge(obs->header, ctx.now_ns, "observation");
  if (stale) {
    // Decide nothing on products older than the pose: stop and wait for the next frame. A
    // verdict that did not come is left to the state machine's validation timeout.
    health().addStale(1);
    awaiting_verdict_ = false;
    if (++stale_steps_ <= 5 || stale_steps_ % 100 == 0) {
      spdlog::warn(
          "{}: frame {}: its map products did not arrive within the wait; robot stopped "
          "for this step (#{})",
          name(), obs->header.source_seq, stale_steps_);
    }
    publishAction(ActionKind::kStop, obs->header);
    publishStatus(obs->header, nav::MissionState::kWaiting, -1.0);
    return;
  }
  onObservation(obs);
}

Status registerMissionStage(StageRegistry& registry) {
  return registry.add("mission", [](const YAML::Node& n) -> Expected<std::unique_ptr<Stage>> {
    ConfigFields f(n, "stage 'mission'");
    std::string name = "mission";
    if (Status s = f.get("name", name); !s) return s;
    MissionStageConfig cfg;
    auto map_node = f.child("map");
    if (!map_node) return map_node.status();
    auto map = parseMapConfig(*map_node, f.where());
    if (!map) return map.status();
    cfg.map = *map;
    std::string instructions, method = "divnav", scope = "all";
    if (Status s = f.get("instructions", instructions); !s) return s;
    if (Status s = f.get("method", method); !s) return s;
    if (Status s = f.get("query_scope", scope); !s) return s;
    if (Status s = f.get("validation", cfg.validation); !s) return s;
    if (Status s = f.get("step_budget", cfg.mission.step_budget); !s) return s;
    if (Status s = f.get("continue_after_not_found", cfg.mission.continue_after_not_found); !s) {
      return s;
    }
    if (Status s = f.get("consensus_top_percent", cfg.consensus_top_percent); !s) return s;
    if (Status s = f.get("look_around_turns", cfg.look_around_turns); !s) return s;
    if (Status s = f.finish(); !s) return s;
    std::size_t start = 0;
    while (start <= instructions.size() && !instructions.empty()) {
      const std::size_t bar = instructions.find('|', start);
      cfg.instructions.push_back(instructions.substr(start, bar - start));
      if (bar == std::string::npos) break;
      start = bar + 1;
    }
    auto m = missionMethodFromName(method);
    if (!m) {
      return Status(ErrorCode::kInvalidArgument,
                    f.where() + ": method must be divnav or onemap, not '" + method + "'");
    }
    cfg.method = *m;
    auto q = queryScopeFromName(scope);
    if (!q) {
      return Status(
          ErrorCode::kInvalidArgument,
          f.where() + ": query_scope must be all, stated or primary, not '" + scope + "'");
    }
    cfg.query_scope = *q;
    if (Status s = cfg.validate(); !s) {
      return Status(s.code(), f.where() + ": " + s.message());
    }
    return std::unique_ptr<Stage>(std::make_unique<MissionStage>(name, cfg));
  });
}

}  // namespace divnav::graph
