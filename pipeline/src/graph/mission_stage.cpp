#include "divnav/graph/mission_stage.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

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
    case MissionMethod::kDivNavPaper:
      return "divnav-paper";
  }
  return "unknown";
}

std::optional<MissionMethod> missionMethodFromName(std::string_view name) noexcept {
  if (name == "divnav") return MissionMethod::kDivNav;
  if (name == "onemap") return MissionMethod::kOneMap;
  if (name == "divnav-paper") return MissionMethod::kDivNavPaper;
  return std::nullopt;
}

Status MissionStageConfig::validate() const {
  if (instructions_from_topic) {
    if (!instructions.empty()) {
      return {ErrorCode::kInvalidArgument,
              "mission: instructions come from the topic: no 'instructions' list as well"};
    }
    if (method != MissionMethod::kDivNav || query_scope != QueryScope::kAll) {
      return {ErrorCode::kInvalidArgument,
              "mission: instructions from the topic are DIV-Nav's with the full query scope "
              "(their producer sets the scope)"};
    }
  } else if (instructions.empty() || instructions.size() > 16) {
    return {ErrorCode::kInvalidArgument, "mission: 1..16 instructions required"};
  }
  for (const auto& i : instructions) {
    if (i.empty()) return {ErrorCode::kInvalidArgument, "mission: empty instruction"};
  }
  if (Status s = missionControllerConfig(*this).validate(); !s) return s;
  if (!(box_half_size_m > 0.0)) {
    return {ErrorCode::kInvalidArgument, "mission: box_half_size_m must be > 0"};
  }
  return Status::ok();
}

nav::MissionControllerConfig missionControllerConfig(const MissionStageConfig& c) {
  nav::MissionControllerConfig n;
  n.grid = c.map.grid;
  n.agent_radius_m = c.map.agent_radius_m;
  n.validate_before_found = c.method != MissionMethod::kOneMap && c.validation;
  n.unsatisfiable = c.unsatisfiable;
  n.unsatisfiable.enabled = c.unsatisfiable.enabled && c.method == MissionMethod::kDivNav;
  n.mission = c.mission;
  n.planner = c.planner;
  n.follower = c.follower;
  n.consensus_top_percent = c.consensus_top_percent;
  n.object_snap_radius_m = c.object_snap_radius_m;
  n.object_reach_m = c.object_reach_m;
  n.face_tolerance_deg = c.face_tolerance_deg;
  n.look_around_turns = c.look_around_turns;
  return n;
}

namespace {

nav::Pose2D poseOf(const ObservationMsg& o) {
  return {o.T_W_C(0, 3), o.T_W_C(1, 3), opticalAxisYaw(o.T_W_C)};
}

ActionKind actionKind(nav::MissionAction a) {
  switch (a) {
    case nav::MissionAction::kMoveForward:
      return ActionKind::kMoveForward;
    case nav::MissionAction::kTurnLeft:
      return ActionKind::kTurnLeft;
    case nav::MissionAction::kTurnRight:
      return ActionKind::kTurnRight;
    case nav::MissionAction::kStop:
      break;
  }
  return ActionKind::kStop;
}

/// The image box of a cube of half size hs around p_W, seen from the frame's camera (the whole
/// image if no corner is in front of it).
PixelBox projectedBox(const ObservationMsg& obs, double x_m, double y_m, double z_m, double hs) {
  Eigen::Matrix4d T_C_W = Eigen::Matrix4d::Identity();  // rigid inverse
  T_C_W.block<3, 3>(0, 0) = obs.T_W_C.block<3, 3>(0, 0).transpose();
  T_C_W.block<3, 1>(0, 3) = -T_C_W.block<3, 3>(0, 0) * obs.T_W_C.block<3, 1>(0, 3);
  const CameraIntrinsics& K = obs.intrinsics;
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  bool any = false;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector4d p_W(x_m + ((k & 1) ? hs : -hs), y_m + ((k & 2) ? hs : -hs),
                              z_m + ((k & 4) ? hs : -hs), 1.0);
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
  return b;
}

}  // namespace

MissionStage::MissionStage(std::string name, const MissionStageConfig& config)
    : Stage(std::move(name)), config_(config), controller_(missionControllerConfig(config)) {
  frame_detections_.reserve(64);
}

Status MissionStage::connect(Bus& bus) {
  if (Status s = config_.validate(); !s) return s;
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
  if (config_.instructions_from_topic) {
    auto i = bus.subscribe<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                           Delivery::kQueue);
    if (!i) return i.status();
    instruction_in_ = *i;
  } else {
    auto i = bus.advertise<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                           name(), 8);
    if (!i) return i.status();
    instruction_out_ = *i;
  }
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
  if (config_.instructions_from_topic) {
    // The controller begins with the first instruction (takeInstruction()).
    started_ = true;
    spdlog::info("{}: waiting for instructions on '{}'", name(), topics::kInstruction.name);
    return Status::ok();
  }
  if (Status s = controller_.begin(static_cast<int>(config_.instructions.size())); !s) return s;
  started_ = true;
  startTarget(0);
  return Status::ok();
}

void MissionStage::takeInstruction() {
  MessageRef<InstructionMsg> newest;
  while (auto m = instruction_in_.take()) {
    if (m->text.empty()) {
      reject("instruction", Status(ErrorCode::kInvalidArgument, "empty text"));
    } else if (m->query_id <= query_id_) {
      reject("instruction",
             Status(ErrorCode::kInvalidArgument, "query id " + std::to_string(m->query_id) +
                                                     " is not newer than the current " +
                                                     std::to_string(query_id_)));
    } else {
      newest = std::move(m);
    }
  }
  if (!newest) return;
  if (controller_.targetIndex() >= 0 && !controller_.finished()) {
    spdlog::info("{}: \"{}\" (query {}) superseded by query {}", name(), instruction_, query_id_,
                 newest->query_id);
  }
  if (Status s = controller_.begin(1); !s) {
    reject("instruction", s);
    return;
  }
  query_id_ = newest->query_id;
  instruction_ = newest->text;
  resetQueryInputs();
  spdlog::info("{}: instruction \"{}\" (query {}, from the topic)", name(), instruction_,
               query_id_);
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
  m->apply_relations = config_.method == MissionMethod::kDivNav;
  instruction_out_.publish(std::move(m));
}

void MissionStage::startTarget(int index) {
  instruction_ = config_.instructions[static_cast<std::size_t>(index)];
  resetQueryInputs();
  sendInstruction(instruction_);
  spdlog::info("{}: target {}/{} \"{}\" (query {}, method {})", name(), index + 1,
               config_.instructions.size(), instruction_, query_id_,
               missionMethodName(config_.method));
}

void MissionStage::resetQueryInputs() {
  query_ready_ = false;
  rejections_at_start_ = controller_.rejections();
  evidence_ = {};
  query_texts_.clear();
  s_comb_complete_ = false;
  candidates_ = {};
  detections_ = {};
  awaiting_verdict_ = false;
  held_.frame.reset();
  s_comb_seq_ = 0;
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
      query_texts_ = q->texts;
      query_texts_.insert(query_texts_.end(), q->relation_texts.begin(), q->relation_texts.end());
      query_ready_ = true;
      if (!decomposition_.understood) {
        spdlog::warn("{}: \"{}\" not understood: {}", name(), instruction_,
                     decomposition_.not_understood_reason);
      }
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
    evidence_ = w->evidence;
    s_comb_seq_ = std::max(s_comb_seq_, w->header.source_seq);
    controller_.combinedChanged();
  }
  lost("combined-map windows", combined_in_.dropped() - lost_before);
  if (auto l = layers_in_.take()) {
    const auto n = static_cast<std::size_t>(g.cellCount());
    if (l->layers.size_x != g.size_x || l->layers.size_y != g.size_y ||
        l->layers.navigable.size() != n || l->layers.occupied.size() != n ||
        l->layers.observed.size() != n) {
      reject("exploration layers", Status(ErrorCode::kSizeMismatch, "another grid"));
    } else {
      layers_seq_ = l->header.source_seq;
      if (Status s =
              controller_.setMap({l->layers.navigable, l->layers.occupied, l->layers.observed});
          !s) {
        reject("exploration layers (planner)", s);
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
    const auto id = static_cast<std::uint32_t>(v->request_id);
    controller_.receiveVerdict(nav::ValidationVerdict{id, v->confirmed()});
    if (id == controller_.requestId()) awaiting_verdict_ = false;
    spdlog::info("{}: validation {} of \"{}\": {} ({})", name(), v->request_id, instruction_,
                 v->confirmed() ? "confirmed" : "rejected", v->reason);
  }
}

void MissionStage::publishAction(nav::MissionAction action, const MsgHeader& h) {
  Loan<ActionMsg> a = action_out_.loan();
  if (!a) {
    lost("action (pool exhausted)", 1);
    return;
  }
  a->header = h;
  a->header.query_epoch = query_id_;  // the query in force for the frame this action leads to
  a->header.search_epoch = controller_.checkedResets();  // and the search within it (C resets)
  a->action_id = ++action_id_;
  a->kind = actionKind(action);
  action_out_.publish(std::move(a));
}

void MissionStage::publishStatus(const MsgHeader& h, nav::MissionState state, double distance,
                                 nav::TerminationReason termination) {
  Loan<MissionStatusMsg> m = status_out_.loan();
  if (!m) {
    lost("mission status (pool exhausted)", 1);
    return;
  }
  const nav::MissionStateMachine& machine = controller_.machine();
  m->header = h;
  m->query_id = query_id_;
  m->target_index = controller_.targetIndex();
  m->target_count =
      config_.instructions_from_topic ? 1 : static_cast<int>(config_.instructions.size());
  m->instruction = instruction_;
  m->state = state;
  m->step = static_cast<std::uint64_t>(std::max(0, machine.stepsInQuery()));
  m->distance_to_goal_m = distance;
  m->found = controller_.found();
  m->finished = controller_.finished();
  m->checked_resets = controller_.checkedResets();
  m->validations = validations_sent_;
  m->rejections = controller_.rejections();
  m->approach_timeouts = static_cast<std::uint32_t>(machine.approachTimeouts());
  m->termination = termination;
  if (termination == nav::TerminationReason::kConstraintNotSatisfied ||
      termination == nav::TerminationReason::kNotUnderstood) {
    m->termination_detail = termination_detail_.substr(0, 1024);
  } else {
    m->termination_detail.clear();
  }
  status_out_.publish(std::move(m));
}

void MissionStage::publishPath(const MsgHeader& h, const nav::PlanReport& plan) {
  Loan<PathMsg> m = path_out_.loan();
  if (!m) return;  // display only
  m->header = h;
  m->query_id = query_id_;
  m->has_goal = true;
  m->goal_is_object = plan.is_object;
  m->goal = plan.goal;
  m->waypoints.clear();
  m->cost = 0.0;
  m->length_m = 0.0;
  m->plan_error = plan.error;
  if (plan.error == nav::PlanError::kNone) {
    m->waypoints = controller_.waypoints();
    m->cost = controller_.path().cost;
    m->length_m = controller_.path().length_m;
  }
  path_out_.publish(std::move(m));
}

void MissionStage::sendValidation(const ObservationMsg& obs, const nav::ValidationOrder& order) {
  Loan<ValidationRequestMsg> r = validation_out_.loan();
  if (!r) {
    lost("validation request (pool exhausted)", 1);
    return;
  }
  r->header = obs.header;
  r->request_id = order.request_id;
  r->query_id = query_id_;
  r->instruction = instruction_;
  r->decomposition = decomposition_;
  r->width_px = obs.width_px;
  r->height_px = obs.height_px;
  r->rgb = obs.rgb;
  r->labels = obs.labels;
  r->candidate_W[0] = order.x_m;
  r->candidate_W[1] = order.y_m;
  r->candidate_W[2] = order.z_m;
  // The box: this frame's detection nearest to the target if one is close, else the latest frame
  // with such a detection, else the projection of a cube around the target point.
  if (order.detection >= 0) {
    r->box = detections_->items[static_cast<std::size_t>(order.detection)].detection.box;
  } else if (held_.frame) {
    const ObservationMsg& f = *held_.frame;
    r->header = f.header;
    r->width_px = f.width_px;
    r->height_px = f.height_px;
    r->rgb = f.rgb;
    r->labels = f.labels;
    r->box = held_.box;
  } else {
    r->box = projectedBox(obs, order.x_m, order.y_m, order.z_m, config_.box_half_size_m);
  }
  validation_out_.publish(std::move(r));
  ++validations_sent_;
  awaiting_verdict_ = true;
}

void MissionStage::logEvents(const nav::MissionStepOutput& out) {
  const nav::MissionEvents& e = out.events;
  const nav::Pose2D& pose = controller_.pose();
  const nav::Waypoint& target = controller_.target();
  if (!e.consensus) reject("consensus input", e.consensus);
  if (e.detection_passed) {
    spdlog::info("{}: \"{}\": detection at ({:.2f}, {:.2f}) passed the consensus filter", name(),
                 instruction_, target.x_m, target.y_m);
  }
  if (e.search_reset) {
    spdlog::info("{}: \"{}\": no candidate left, searched map C reset ({})", name(), instruction_,
                 controller_.checkedResets());
  }
  if (e.obstacle_added) {
    spdlog::info("{}: stuck at ({:.2f}, {:.2f}): obstacle added ahead ({} so far)", name(),
                 pose.x_m, pose.y_m, controller_.obstacleCount());
  }
  if (const std::uint64_t n = controller_.planFailures();
      e.plan_failed && out.plan && (n <= 5 || n % 50 == 0)) {
    spdlog::info("{}: no path from ({:.2f}, {:.2f}) to the {} at ({:.2f}, {:.2f}): {} (#{})",
                 name(), pose.x_m, pose.y_m, out.plan->is_object ? "object" : "search goal",
                 out.plan->goal.x_m, out.plan->goal.y_m, nav::planErrorName(out.plan->error), n);
  }
  if (e.approach_blocked) {
    spdlog::info("{}: \"{}\": cannot get within {:.1f} m of ({:.2f}, {:.2f}); place marked", name(),
                 instruction_, config_.object_reach_m, target.x_m, target.y_m);
  }
  if (out.state == nav::MissionState::kFound) {
    spdlog::info("{}: FOUND \"{}\" at ({:.2f}, {:.2f}) after {} steps", name(), instruction_,
                 pose.x_m, pose.y_m, controller_.machine().stepsInQuery());
  } else if (out.state == nav::MissionState::kTerminatedNotFound) {
    spdlog::info("{}: gave up on \"{}\" ({}) after {} steps{}{}", name(), instruction_,
                 nav::terminationReasonName(out.termination), controller_.machine().stepsInQuery(),
                 termination_detail_.empty() ? "" : ": ", termination_detail_);
  }
}

std::string MissionStage::unsatisfiedDetail() const {
  const GridGeometry& g = config_.map.grid;
  const auto where = [&](int cell) {
    if (cell < 0) return std::string("nowhere");
    const CellIndex c = g.fromLinear(cell);
    return fmt::format("({:.1f}, {:.1f})", g.centerX(c.ix), g.centerY(c.iy));
  };
  std::string d = "not_found: constraint not satisfied:";
  for (const dataflow::TextPeak& t : evidence_.texts) {
    const std::string text = t.layer >= 0 && static_cast<std::size_t>(t.layer) < query_texts_.size()
                                 ? query_texts_[static_cast<std::size_t>(t.layer)]
                                 : "#" + std::to_string(t.layer);
    d += fmt::format(" '{}' peaks at {:.2f} at {};", text, t.value, where(t.cell));
  }
  d += fmt::format(
      " where all of it holds the map reaches {:.2f} at {} (level {:.2f}, margin {:.2f});"
      " {} place(s) rejected in this search; the map ({} observed cells) grew by less than "
      "{:.0f} % over the last {} steps",
      evidence_.peak, where(evidence_.peak_cell), evidence_.level, config_.unsatisfiable.margin,
      controller_.rejections() - rejections_at_start_, controller_.observedCells(),
      100.0 * config_.unsatisfiable.max_growth, config_.unsatisfiable.window_steps);
  return d;
}

void MissionStage::onObservation(const MessageRef<ObservationMsg>& ref) {
  const ObservationMsg& obs = *ref;
  const MsgHeader& h = obs.header;
  if (config_.instructions_from_topic && controller_.targetIndex() < 0) {
    // No instruction yet: stand still.
    publishAction(controller_.standStill().action, h);
    publishStatus(h, nav::MissionState::kWaiting, -1.0);
    return;
  }
  nav::MissionStepInput in;
  in.pose = poseOf(obs);
  in.query_ready = query_ready_;
  in.products_ready = candidates_ && s_comb_complete_;
  if (candidates_) {
    in.candidates = candidates_->items;
    in.chosen_index = candidates_->chosen_index;
  }
  in.s_comb = s_comb_;
  frame_detections_.clear();
  if (detections_ && detections_->header.source_seq == h.source_seq) {
    for (const DetectionItem& d : detections_->items) {
      frame_detections_.push_back(
          {d.has_position, d.position_W[0], d.position_W[1], d.position_W[2], d.detection.score});
    }
  }
  in.detections = frame_detections_;
  in.not_understood = query_ready_ && !decomposition_.understood;
  if (evidence_.valid)
    in.satisfaction = nav::MissionStepInput::Satisfaction{evidence_.level, evidence_.peak};
  auto stepped = controller_.step(in);
  if (!stepped) {
    reject("mission step input", stepped.status());
    publishAction(controller_.standStill().action, h);
    return;
  }
  const nav::MissionStepOutput& out = *stepped;
  termination_detail_.clear();
  if (out.termination == nav::TerminationReason::kNotUnderstood) {
    termination_detail_ =
        "not_found: instruction not understood: " + decomposition_.not_understood_reason;
  } else if (out.termination == nav::TerminationReason::kConstraintNotSatisfied) {
    termination_detail_ = unsatisfiedDetail();
  }
  if (out.target_started) startTarget(controller_.targetIndex());
  logEvents(out);
  if (spdlog::should_log(spdlog::level::debug) && candidates_) {
    spdlog::debug(
        "{}: frame {} pose ({:.3f}, {:.3f}, {:.3f}) state {} candidates {} (frame {}) chosen {}",
        name(), h.source_seq, in.pose.x_m, in.pose.y_m, in.pose.yaw_rad,
        nav::missionStateName(out.state), candidates_->items.size(), candidates_->header.source_seq,
        candidates_->chosen_index);
  }
  if (out.held == nav::HeldFrameChange::kHold) {
    held_.frame = ref.share();
    held_.box = detections_->items[static_cast<std::size_t>(out.held_detection)].detection.box;
  } else if (out.held == nav::HeldFrameChange::kRelease) {
    held_.frame.reset();
  }
  if (out.plan) publishPath(h, *out.plan);
  if (out.validation) sendValidation(obs, *out.validation);
  publishAction(out.action, h);
  publishStatus(h, out.state, out.distance_m, out.termination);
}

bool MissionStage::inputsReadyFor(const MsgHeader& frame) const noexcept {
  // The answer to the query in force for the frame (lockstep has it in the same step).
  if (frame.query_epoch > query_set_seen_) return false;
  // Waiting for the decomposition, or done: nothing of the frame is used. (A frame on which the
  // next target starts still waits for its products: in lockstep they are computed before the
  // next instruction goes out.)
  if (!query_ready_ || controller_.finished()) return true;
  const std::uint64_t seq = frame.source_seq;
  if (awaiting_verdict_) return false;
  return candidates_ && candidates_->header.source_seq >= seq && layers_seq_ &&
         *layers_seq_ >= seq && s_comb_seq_ >= seq && detections_ &&
         detections_->header.source_seq >= seq;
}

void MissionStage::tick(const TickContext& ctx) {
  if (!started_) return;
  if (config_.instructions_from_topic) takeInstruction();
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
    const nav::MissionStepOutput out = controller_.standStill();
    publishAction(out.action, obs->header);
    publishStatus(obs->header, out.state, out.distance_m);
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
    std::string instructions, method = "divnav", scope = "all", from = "config";
    if (Status s = f.get("instructions", instructions); !s) return s;
    if (Status s = f.get("instructions_from", from); !s) return s;
    if (from == "topic") {
      cfg.instructions_from_topic = true;
    } else if (from != "config") {
      return Status(ErrorCode::kInvalidArgument,
                    f.where() + ": instructions_from must be config or topic, not '" + from + "'");
    }
    if (Status s = f.get("method", method); !s) return s;
    if (Status s = f.get("query_scope", scope); !s) return s;
    if (Status s = f.get("validation", cfg.validation); !s) return s;
    if (Status s = f.get("step_budget", cfg.mission.step_budget); !s) return s;
    if (Status s = f.get("continue_after_not_found", cfg.mission.continue_after_not_found); !s) {
      return s;
    }
    if (Status s = f.get("consensus_top_percent", cfg.consensus_top_percent); !s) return s;
    if (Status s = f.get("look_around_turns", cfg.look_around_turns); !s) return s;
    if (Status s = f.get("end_unsatisfiable", cfg.unsatisfiable.enabled); !s) return s;
    if (Status s = f.get("unsatisfiable_margin", cfg.unsatisfiable.margin); !s) return s;
    if (Status s = f.get("unsatisfiable_window_steps", cfg.unsatisfiable.window_steps); !s) {
      return s;
    }
    if (Status s = f.get("unsatisfiable_max_growth", cfg.unsatisfiable.max_growth); !s) return s;
    if (Status s = f.get("unsatisfiable_min_steps", cfg.unsatisfiable.min_steps); !s) return s;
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
      return Status(
          ErrorCode::kInvalidArgument,
          f.where() + ": method must be divnav, divnav-paper or onemap, not '" + method + "'");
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
