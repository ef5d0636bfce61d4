#include "divnav/nav/mission_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "divnav/map/exploration_layers.hpp"

namespace divnav::nav {
namespace {

PlannerConfig objectPlannerConfig(const MissionControllerConfig& c) {
  PlannerConfig p = c.planner;
  p.snap_radius_m = std::max(p.snap_radius_m, c.object_snap_radius_m);
  return p;
}

std::size_t cellsOf(const GridGeometry& g) {
  return static_cast<std::size_t>(std::max<std::int64_t>(0, g.cellCount()));
}

}  // namespace

Status UnsatisfiableConfig::validate() const {
  if (!(std::isfinite(margin) && margin >= 0.0f) || window_steps < 1 ||
      window_steps > kMaxWindowSteps || !(max_growth >= 0.0 && max_growth <= 1.0) ||
      !(std::isfinite(level_stability) && level_stability >= 0.0f) || min_steps < 0) {
    return {ErrorCode::kInvalidArgument,
            "mission: unsatisfiable: margin and level_stability finite and >= 0, window_steps "
            "in 1.." +
                std::to_string(kMaxWindowSteps) + ", max_growth in [0, 1], min_steps >= 0"};
  }
  return Status::ok();
}

Status MissionControllerConfig::validate() const {
  if (grid.size_x <= 0 || grid.size_y <= 0 || !(grid.cell_size_m > 0.0) ||
      !std::isfinite(grid.cell_size_m) || !(agent_radius_m >= 0.0)) {
    return {ErrorCode::kInvalidArgument,
            "mission: the grid needs cells and a cell size > 0, agent_radius_m >= 0"};
  }
  if (Status s = mission.validate(); !s) return s;
  if (Status s = planner.validate(); !s) return s;
  if (Status s = follower.validate(); !s) return s;
  if (Status s = unsatisfiable.validate(); !s) return s;
  if (!(consensus_top_percent > 0.0 && consensus_top_percent <= 100.0)) {
    return {ErrorCode::kInvalidArgument, "mission: consensus_top_percent must be in (0, 100]"};
  }
  if (look_around_turns < 0) {
    return {ErrorCode::kInvalidArgument, "mission: look_around_turns must be >= 0"};
  }
  if (!(object_snap_radius_m >= 0.0) || !(object_reach_m > 0.0) ||
      !(face_tolerance_deg > 0.0 && face_tolerance_deg < 180.0)) {
    return {ErrorCode::kInvalidArgument,
            "mission: object_snap_radius_m >= 0, object_reach_m > 0, face_tolerance_deg in "
            "(0, 180)"};
  }
  return Status::ok();
}

MissionController::MissionController(const MissionControllerConfig& config)
    : config_(config),
      machine_(config.mission),
      consensus_(config.consensus_top_percent, cellsOf(config.grid)) {
  path_.cells.reserve(4096);
  waypoints_.reserve(4096);
  map_detections_.reserve(64);
  detection_z_.reserve(64);
  artificial_obstacles_.reserve(kMaxArtificialObstacles);
}

Status MissionController::begin(int target_count) {
  if (Status s = config_.validate(); !s) return s;
  if (target_count < 1 || target_count > kMaxTargets) {
    return {ErrorCode::kInvalidArgument, "mission: 1..16 targets required"};
  }
  if (Status s = planner_.setConfig(objectPlannerConfig(config_)); !s) return s;
  if (Status s = follower_.setConfig(config_.follower); !s) return s;
  if (Status s = machine_.begin(target_count); !s) return s;
  started_ = true;
  // Again after an earlier episode (a robot's next instruction): nothing of it carries over but
  // the artificial obstacles (the robot is still in the same place).
  finished_ = false;
  next_pending_ = false;
  found_ = 0;
  startTarget(0);
  return Status::ok();
}

void MissionController::startTarget(int index) noexcept {
  target_index_ = index;
  consensus_dirty_ = false;
  exclusions_.clear();
  checked_resets_ = 0;
  deciding_steps_ = 0;
  look_turns_ = 0;
  creep_steps_ = 0;
  verdict_.reset();
  request_open_ = false;
  approach_blocked_ = false;
  planned_goal_.reset();
  follower_.clearPath();
}

Status MissionController::setMap(const PlanningLayers& layers) {
  if (!started_) return {ErrorCode::kInvalidArgument, "mission: setMap() before begin()"};
  const std::size_t n = cellsOf(config_.grid);
  if (layers.navigable.size() != n || layers.occupied.size() != n || layers.observed.size() != n) {
    return {ErrorCode::kSizeMismatch, "mission: the layers are not dense over the grid"};
  }
  navigable_.assign(layers.navigable.begin(), layers.navigable.end());
  occupied_.assign(layers.occupied.begin(), layers.occupied.end());
  observed_.assign(layers.observed.begin(), layers.observed.end());
  observed_cells_ = static_cast<std::size_t>(std::count(observed_.begin(), observed_.end(), 1));
  have_layers_ = true;
  ++map_seq_;
  consensus_dirty_ = true;
  Status s = setPlannerMap();
  if (s) have_map_ = true;
  return s;
}

Status MissionController::setPlannerMap() {
  const GridGeometry& g = config_.grid;
  if (artificial_obstacles_.empty()) return planner_.setMap(g, navigable_, occupied_);
  // Cells the agent was stuck in front of are obstacles (dilated by the navigable kernel's
  // half-width, as the update stage dilates the occupied layer).
  planner_navigable_.assign(navigable_.begin(), navigable_.end());
  planner_occupied_.assign(occupied_.begin(), occupied_.end());
  const int r = navigableKernelCells(config_.agent_radius_m, g.cell_size_m) / 2;
  for (const CellIndex& c : artificial_obstacles_) {
    planner_occupied_[static_cast<std::size_t>(g.linear(c))] = 1;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const CellIndex d{c.ix + dx, c.iy + dy};
        if (g.contains(d)) planner_navigable_[static_cast<std::size_t>(g.linear(d))] = 0;
      }
    }
  }
  return planner_.setMap(g, planner_navigable_, planner_occupied_);
}

void MissionController::noteStuck(MissionStepOutput& out) {
  // OneMap (navigator add_data): the same cell and heading for more than 5 steps while following
  // a path means something the map does not show blocks the way: mark the cell ahead as an
  // obstacle and plan around it. Here: forward actions that did not move the agent.
  const bool same = std::abs(pose_.x_m - last_pose_.x_m) < 0.01 &&
                    std::abs(pose_.y_m - last_pose_.y_m) < 0.01 &&
                    std::abs(wrapAngleRad(pose_.yaw_rad - last_pose_.yaw_rad)) < 1e-3;
  stuck_steps_ = same && last_action_ == MissionAction::kMoveForward ? stuck_steps_ + 1 : 0;
  last_pose_ = pose_;
  if (stuck_steps_ <= 5 || !have_layers_) return;
  stuck_steps_ = 0;
  const GridGeometry& g = config_.grid;
  // Two cells ahead: the dilation then blocks the way forward, not the agent's own cell.
  const double ahead_m = 2.0 * g.cell_size_m;
  const auto cell = g.cellAt(pose_.x_m + ahead_m * std::cos(pose_.yaw_rad),
                             pose_.y_m + ahead_m * std::sin(pose_.yaw_rad));
  if (!cell || artificial_obstacles_.size() >= kMaxArtificialObstacles) return;
  artificial_obstacles_.push_back(*cell);
  out.events.obstacle_added = true;
  if (setPlannerMap()) ++map_seq_;  // replan on the changed map
}

MissionStepOutput MissionController::finish(MissionAction action, MissionState state) noexcept {
  last_action_ = action;
  MissionStepOutput out;
  out.action = action;
  out.state = state;
  return out;
}

MissionStepOutput MissionController::standStill() noexcept {
  return finish(MissionAction::kStop, MissionState::kWaiting);
}

Status MissionController::checkInput(const MissionStepInput& in) const {
  if (!started_) return {ErrorCode::kInvalidArgument, "mission: step() before begin()"};
  if (!in.pose.isFinite()) return {ErrorCode::kInvalidArgument, "mission: pose is not finite"};
  if (in.products_ready && in.s_comb.size() != cellsOf(config_.grid)) {
    return {ErrorCode::kSizeMismatch, "mission: S_comb is not dense over the grid"};
  }
  return Status::ok();
}

void MissionController::projectDetections(const MissionStepInput& in) {
  // Detections of the primary target, projected into the map.
  const GridGeometry& g = config_.grid;
  map_detections_.clear();
  detection_z_.clear();
  for (const FrameDetection& d : in.detections) {
    if (!d.has_position || !std::isfinite(d.x_m) || !std::isfinite(d.y_m)) continue;
    auto cell = g.cellAt(d.x_m, d.y_m);
    if (!cell) continue;
    MapDetection md;
    md.cell = *cell;
    md.x_m = d.x_m;
    md.y_m = d.y_m;
    md.detector_score = d.score;
    md.s_comb = in.s_comb[static_cast<std::size_t>(g.linear(*cell))];
    map_detections_.push_back(md);
    detection_z_.push_back(d.z_m);
  }
}

int MissionController::targetDetection(std::span<const FrameDetection> detections) const noexcept {
  int best = -1;
  double best_d = 0.75;
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const FrameDetection& d = detections[i];
    if (!d.has_position) continue;
    const double dist = distanceM(d.x_m, d.y_m, target_.x_m, target_.y_m);
    if (dist <= best_d) {
      best_d = dist;
      best = static_cast<int>(i);
    }
  }
  return best;
}

Expected<MissionStepOutput> MissionController::step(const MissionStepInput& in) {
  if (Status s = checkInput(in); !s) return s;
  pose_ = in.pose;
  if (finished_) return finish(MissionAction::kStop, MissionState::kComplete);
  if (next_pending_) {
    next_pending_ = false;
    if (Status s = machine_.nextQuery(); !s || machine_.state() == MissionState::kComplete) {
      finished_ = true;
      return finish(MissionAction::kStop, MissionState::kComplete);
    }
    startTarget(machine_.queryIndex());
    // The inputs were the previous target's: the new query's decomposition is not here yet.
    MissionStepOutput out = finish(MissionAction::kStop, MissionState::kWaiting);
    out.target_started = true;
    return out;
  }
  if (in.query_ready && in.not_understood && machine_.state() == MissionState::kSearching) {
    // Nothing to search for: end the query now (its products never come).
    MissionInput mi;
    mi.pose = pose_;
    mi.give_up = TerminationReason::kNotUnderstood;
    auto stepped = machine_.step(mi);
    if (!stepped) return stepped.status();
    if (config_.mission.continue_after_not_found) {
      next_pending_ = true;
    } else {
      finished_ = true;
    }
    MissionStepOutput out = finish(MissionAction::kStop, stepped->state);
    out.termination = stepped->termination;
    return out;
  }
  if (!in.query_ready || !in.products_ready || !have_map_) {
    // Waiting for the decomposition and the first map products of this query: look around.
    return finish(in.query_ready ? MissionAction::kTurnLeft : MissionAction::kStop,
                  MissionState::kWaiting);
  }
  MissionStepOutput out;
  if (consensus_dirty_ && have_layers_) {
    if (Status s = consensus_.update(in.s_comb, observed_); !s) out.events.consensus = s;
    consensus_dirty_ = false;
  }
  projectDetections(in);
  const MissionState before = machine_.state();
  MissionInput mi;
  mi.pose = pose_;
  mi.candidate_count = GoalSelector::eligibleCount(in.candidates, exclusions_);
  mi.detections = map_detections_;
  mi.consensus_threshold = consensus_.threshold();
  mi.approach_blocked = approach_blocked_ && before == MissionState::kApproaching;
  mi.arrived = arrived_ && before == MissionState::kApproaching;
  const int sighting = before == MissionState::kApproaching ? targetDetection(in.detections) : -1;
  if (sighting >= 0) {
    const FrameDetection& d = in.detections[static_cast<std::size_t>(sighting)];
    mi.refined_target = Waypoint{d.x_m, d.y_m};
  }
  mi.verdict = verdict_;
  verdict_.reset();
  {
    // The unsatisfiable test's window (every deciding step; the test itself only searching).
    const UnsatisfiableConfig& u = config_.unsatisfiable;
    constexpr std::size_t kRing = UnsatisfiableConfig::kMaxWindowSteps + 1;
    WindowEntry& now = window_[static_cast<std::size_t>(deciding_steps_) % kRing];
    now = {observed_cells_, in.satisfaction ? in.satisfaction->level : 0.0f,
           in.satisfaction.has_value()};
    if (u.enabled && before == MissionState::kSearching && in.satisfaction &&
        deciding_steps_ >= u.window_steps && machine_.stepsInQuery() >= u.min_steps) {
      const WindowEntry& then =
          window_[static_cast<std::size_t>(deciding_steps_ - u.window_steps) % kRing];
      const std::size_t grown = now.observed - std::min(now.observed, then.observed);
      const double growth =
          now.observed > 0 ? static_cast<double>(grown) / static_cast<double>(now.observed) : 1.0;
      if (then.has_level && growth < u.max_growth &&
          std::abs(now.level - then.level) <= u.level_stability &&
          in.satisfaction->level - in.satisfaction->peak >= u.margin) {
        mi.give_up = TerminationReason::kConstraintNotSatisfied;
      }
    }
    ++deciding_steps_;
  }
  auto stepped = machine_.step(mi);
  if (!stepped) return stepped.status();  // not reached: the input was checked above
  const MissionOutput& mo = *stepped;
  approach_blocked_ = false;
  arrived_ = false;
  if (before == MissionState::kSearching && mo.state != MissionState::kSearching && mo.has_target) {
    target_ = mo.target;
    for (std::size_t i = 0; i < map_detections_.size(); ++i) {
      if (map_detections_[i].x_m == target_.x_m && map_detections_[i].y_m == target_.y_m) {
        target_z_ = detection_z_[i];
      }
    }
    out.events.detection_passed = true;
  } else if (sighting >= 0 && mo.has_target) {
    target_ = mo.target;  // refined by the newer sighting
    target_z_ = in.detections[static_cast<std::size_t>(sighting)].z_m;
  }
  if (mo.has_target &&
      (mo.state == MissionState::kApproaching || mo.state == MissionState::kValidating)) {
    if (const int d = targetDetection(in.detections); d >= 0) {
      out.held = HeldFrameChange::kHold;
      out.held_detection = d;
    }
  } else {
    out.held = HeldFrameChange::kRelease;
  }
  if (mo.no_goal_reset) {
    // No goal left (OneMap): the map owner resets C when the status shows the count grow, and
    // the search goals reached so far are open again. Rejected places stay rejected.
    ++checked_resets_;
    exclusions_.clearVisited();
    planned_goal_.reset();
    out.events.search_reset = true;
  }
  if (mo.mark_searched) {
    (void)exclusions_.reject(mo.searched_place, mo.searched_radius_m);
    ++rejections_;
    planned_goal_.reset();
  }
  if (mo.request_validation) {
    request_id_ = mo.validation_request_id;
    if (!config_.validate_before_found) {
      verdict_ = ValidationVerdict{request_id_, true};  // no validation: FOUND on consensus
    } else {
      request_open_ = true;
    }
  }
  // The search goal, after this step's rejection (if any).
  const int goal = GoalSelector::resolve(in.candidates, in.chosen_index, exclusions_);

  MissionAction action = MissionAction::kStop;
  double distance = -1.0;
  switch (mo.state) {
    case MissionState::kFound:
      ++found_;
      next_pending_ = true;
      distance = distanceM(pose_.x_m, pose_.y_m, target_.x_m, target_.y_m);
      break;
    case MissionState::kTerminatedNotFound:
      if (config_.mission.continue_after_not_found) {
        next_pending_ = true;
      } else {
        finished_ = true;
      }
      break;
    case MissionState::kValidating: {
      distance = distanceM(pose_.x_m, pose_.y_m, target_.x_m, target_.y_m);
      const double err = wrapAngleRad(std::atan2(target_.y_m - pose_.y_m, target_.x_m - pose_.x_m) -
                                      pose_.yaw_rad);
      const double tol = config_.face_tolerance_deg * M_PI / 180.0;
      if (request_open_ && std::abs(err) > tol) {
        action = err > 0 ? MissionAction::kTurnLeft : MissionAction::kTurnRight;
      } else if (request_open_) {
        out.validation = ValidationOrder{request_id_, target_.x_m, target_.y_m, target_z_,
                                         targetDetection(in.detections)};
        request_open_ = false;
      }
      break;
    }
    case MissionState::kApproaching: {
      distance = distanceM(pose_.x_m, pose_.y_m, target_.x_m, target_.y_m);
      bool blocked = false, arrived = false;
      action = followTo(target_, true, out, blocked, arrived);
      out.events.approach_blocked = blocked;
      approach_blocked_ = blocked;
      arrived_ = arrived;
      break;
    }
    case MissionState::kSearching: {
      out.search_goal = goal;
      if (goal >= 0) {
        const NavCandidate& c = in.candidates[static_cast<std::size_t>(goal)];
        const Waypoint search_goal{c.x_m, c.y_m};
        distance = distanceM(pose_.x_m, pose_.y_m, search_goal.x_m, search_goal.y_m);
        bool blocked = false, arrived = false;
        action = followTo(search_goal, false, out, blocked, arrived);
      } else {
        action = MissionAction::kTurnLeft;  // no candidate this step: look around
      }
      break;
    }
    default:
      break;
  }
  last_action_ = action;
  out.action = action;
  out.state = mo.state;
  out.distance_m = distance;
  out.termination =
      mo.state == MissionState::kTerminatedNotFound ? mo.termination : TerminationReason::kNone;
  return out;
}

std::optional<MissionAction> MissionController::turnToFace(const Waypoint& p) const noexcept {
  const double err = wrapAngleRad(std::atan2(p.y_m - pose_.y_m, p.x_m - pose_.x_m) - pose_.yaw_rad);
  const double half_turn = 0.5 * config_.follower.turn_step_deg * M_PI / 180.0;
  if (err > half_turn) return MissionAction::kTurnLeft;
  if (err < -half_turn) return MissionAction::kTurnRight;
  return std::nullopt;
}

MissionAction MissionController::followTo(const Waypoint& goal, bool is_object,
                                          MissionStepOutput& out, bool& blocked, bool& arrived) {
  blocked = false;
  arrived = false;
  noteStuck(out);
  const double moved_m = planned_goal_
                             ? distanceM(goal.x_m, goal.y_m, planned_goal_->x_m, planned_goal_->y_m)
                             : std::numeric_limits<double>::infinity();
  const bool new_goal = !planned_goal_ || planned_is_object_ != is_object || moved_m > 0.05;
  // A refined object position (newer sighting, a few cm to decimetres) is the same object: the
  // look-around count at an unreachable path end goes on, or it would never run out.
  const bool other_goal = new_goal && (!is_object || moved_m > 0.5);
  if (other_goal) {
    look_turns_ = 0;
    creep_steps_ = 0;
  }
  if (new_goal || planned_map_seq_ != map_seq_ || !follower_.hasPath()) {
    // An object may be seen across space not yet mapped as navigable: head for the reachable
    // cell nearest to it and replan as the map grows.
    const PlanResult plan =
        is_object ? planner_.planWorldTowards(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m, path_)
                  : planner_.planWorld(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m, path_);
    planned_goal_ = goal;
    planned_is_object_ = is_object;
    planned_map_seq_ = map_seq_;
    if (plan.ok()) {
      const bool had_end = !waypoints_.empty();
      const double old_gap_m =
          had_end ? distanceM(waypoints_.back().x_m, waypoints_.back().y_m, goal.x_m, goal.y_m)
                  : 0.0;
      pathToWaypoints(planner_.grid(), path_, waypoints_);
      const double gap_m =
          distanceM(waypoints_.back().x_m, waypoints_.back().y_m, goal.x_m, goal.y_m);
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
      ++plan_failures_;
      out.events.plan_failed = true;
    }
    out.plan = PlanReport{goal, is_object, plan.error};
  }
  if (!follower_.hasPath()) {
    blocked = true;
    return MissionAction::kTurnLeft;  // look around: the map may open a way
  }
  if (is_object && !waypoints_.empty()) {
    // At the end of the path to the object: arrived if the end is close enough to the object,
    // else the object cannot be approached (blocked).
    const Waypoint& end = waypoints_.back();
    const double to_end = distanceM(pose_.x_m, pose_.y_m, end.x_m, end.y_m);
    const double end_to_object = distanceM(end.x_m, end.y_m, goal.x_m, goal.y_m);
    if (to_end <= 0.2) {
      // Arrived only when the agent itself is within reach (the success radius): the path end
      // may be within reach while the agent stopped up to 0.2 m short of it, which made FOUNDs
      // land 0.5-0.7 m from the object.
      arrived = distanceM(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m) <= config_.object_reach_m;
      if (arrived) return MissionAction::kStop;
      if (end_to_object <= config_.object_reach_m && creep_steps_ < kMaxCreepSteps) {
        ++creep_steps_;  // face the object and step towards it (bounded: it may be blocked)
        return turnToFace(goal).value_or(MissionAction::kMoveForward);
      }
      // As close as the map allows for now: look around so the map can grow towards the object
      // (each new map replans); blocked after a full look-around without a better path end.
      if (++look_turns_ > config_.look_around_turns) {
        blocked = true;
        return MissionAction::kStop;
      }
      return MissionAction::kTurnLeft;
    }
  }
  auto act = follower_.nextAction(pose_);
  if (!act) return MissionAction::kStop;
  switch (*act) {
    case FollowerAction::kForward:
      return MissionAction::kMoveForward;
    case FollowerAction::kTurnLeft:
      return MissionAction::kTurnLeft;
    case FollowerAction::kTurnRight:
      return MissionAction::kTurnRight;
    case FollowerAction::kStop:
      break;
  }
  if (is_object && !waypoints_.empty()) {
    // Within the follower's tolerance of the path end but not yet at it: creep to the end.
    return turnToFace(waypoints_.back()).value_or(MissionAction::kMoveForward);
  }
  // A search goal reached: face the goal point first (a cluster's peak may lie on the furniture
  // beside the path end), then look around, then move on.
  if (look_turns_ == 0 && distanceM(pose_.x_m, pose_.y_m, goal.x_m, goal.y_m) > 0.25) {
    if (auto turn = turnToFace(goal)) return *turn;
  }
  if (++look_turns_ >= config_.look_around_turns) {
    (void)exclusions_.visit(goal);
    look_turns_ = 0;
    planned_goal_.reset();
  }
  return MissionAction::kTurnLeft;
}

}  // namespace divnav::nav
