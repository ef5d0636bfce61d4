// Codecs of the navigation and mission topics: candidates, action, path, mission status, simulated
// ground truth.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec_support.hpp"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/sequence.hpp"

namespace divnav::bridge {

using namespace dataflow;
using namespace detail;

// ---- candidates -------------------------------------------------------------------------------

Status CandidatesCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  items_.resize(m.items.size());
  for (std::size_t i = 0; i < m.items.size(); ++i) {
    const nav::NavCandidate& c = m.items[i];
    divnav_msg_Candidate& o = items_[i];
    o.kind = c.source == nav::CandidateSource::kCluster ? divnav_msg_CANDIDATE_CLUSTER
                                                        : divnav_msg_CANDIDATE_FRONTIER;
    o.x_W_m = c.x_m;
    o.y_W_m = c.y_m;
    o.row = static_cast<std::uint32_t>(std::max(0, c.cell.iy));
    o.col = static_cast<std::uint32_t>(std::max(0, c.cell.ix));
    o.score = c.score;
    o.size_cells = static_cast<std::uint32_t>(std::max(0, c.size_cells));
  }
  dds::lend(s_.items, items_);
  s_.chosen_index = m.chosen_index;
  return write(s_);
}

Expected<bool> CandidatesCodec::decode(const Idl& s, Msg& out) {
  const auto items = dds::view(s.items);
  if (s.chosen_index < -1 || s.chosen_index >= static_cast<std::int32_t>(items.size())) {
    return err(ErrorCode::kOutOfRange, "candidates: chosen_index outside the items");
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.chosen_index = s.chosen_index;
  out.items.resize(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const divnav_msg_Candidate& c = items[i];
    if (enumBits(c.kind) > divnav_msg_CANDIDATE_CLUSTER) {
      return err(ErrorCode::kOutOfRange, "candidates: unknown kind");
    }
    if (!std::isfinite(c.x_W_m) || !std::isfinite(c.y_W_m) || !std::isfinite(c.score)) {
      return err(ErrorCode::kNonFinite, "candidates: non-finite position or score");
    }
    nav::NavCandidate& o = out.items[i];
    o.source = enumBits(c.kind) == divnav_msg_CANDIDATE_CLUSTER ? nav::CandidateSource::kCluster
                                                                : nav::CandidateSource::kFrontier;
    o.x_m = c.x_W_m;
    o.y_m = c.y_W_m;
    o.cell = CellIndex{static_cast<int>(c.col), static_cast<int>(c.row)};
    o.score = c.score;
    o.size_cells = static_cast<int>(c.size_cells);
  }
  return true;
}

// ---- action -----------------------------------------------------------------------------------

Status ActionCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.action_id = m.action_id;
  s_.kind = static_cast<divnav_msg_ActionKind>(static_cast<int>(m.kind));
  s_.linear_mps = m.linear_mps;
  s_.angular_radps = m.angular_radps;
  s_.duration_s = m.duration_s;
  return write(s_);
}

Expected<bool> ActionCodec::decode(const Idl& s, Msg& out) {
  if (enumBits(s.kind) > divnav_msg_ACTION_VELOCITY)
    return err(ErrorCode::kOutOfRange, "action: kind");
  for (Status st : {finiteScalar(s.linear_mps, "action.linear_mps"),
                    finiteScalar(s.angular_radps, "action.angular_radps"),
                    finiteScalar(s.duration_s, "action.duration_s")}) {
    if (!st) return st;
  }
  if (s.duration_s < 0.0) return err(ErrorCode::kOutOfRange, "action: negative duration");
  fromHeader(s.header, out.header);
  out.action_id = s.action_id;
  out.kind = static_cast<ActionKind>(enumBits(s.kind));
  out.linear_mps = s.linear_mps;
  out.angular_radps = s.angular_radps;
  out.duration_s = s.duration_s;
  return true;
}

// ---- mission ----------------------------------------------------------------------------------

// The IDL enums list the C++ enumerators in their order (the codecs cast between them).
static_assert(divnav_msg_PLAN_OK == static_cast<int>(nav::PlanError::kNone) &&
              divnav_msg_PLAN_NO_PATH == static_cast<int>(nav::PlanError::kNoPath) &&
              divnav_msg_PLAN_TIMEOUT == static_cast<int>(nav::PlanError::kTimeout));
static_assert(divnav_msg_MISSION_IDLE == static_cast<int>(nav::MissionState::kIdle) &&
              divnav_msg_MISSION_FOUND == static_cast<int>(nav::MissionState::kFound) &&
              divnav_msg_MISSION_WAITING == static_cast<int>(nav::MissionState::kWaiting));
static_assert(divnav_msg_TERMINATION_NONE == static_cast<int>(nav::TerminationReason::kNone) &&
              divnav_msg_TERMINATION_STEP_BUDGET ==
                  static_cast<int>(nav::TerminationReason::kStepBudget) &&
              divnav_msg_TERMINATION_APPROACH_TIMEOUT ==
                  static_cast<int>(nav::TerminationReason::kApproachTimeout) &&
              divnav_msg_TERMINATION_CONSTRAINT_NOT_SATISFIED ==
                  static_cast<int>(nav::TerminationReason::kConstraintNotSatisfied) &&
              divnav_msg_TERMINATION_NOT_UNDERSTOOD ==
                  static_cast<int>(nav::TerminationReason::kNotUnderstood));

// ---- path -------------------------------------------------------------------------------------

Status PathCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.waypoints.size() > divnav_msg_kMaxPathPoints) {
    return err(ErrorCode::kOutOfRange, "path: more than kMaxPathPoints waypoints");
  }
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  s_.has_goal = m.has_goal;
  s_.goal_is_object = m.goal_is_object;
  s_.goal_W = {m.goal.x_m, m.goal.y_m};
  points_.resize(m.waypoints.size());
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    points_[i] = {m.waypoints[i].x_m, m.waypoints[i].y_m};
  }
  dds::lend(s_.points, points_);
  s_.cost = m.cost;
  s_.length_m = m.length_m;
  s_.plan_error = static_cast<divnav_msg_PlanError>(m.plan_error);
  return write(s_);
}

Expected<bool> PathCodec::decode(const Idl& s, Msg& out) {
  const auto points = dds::view(s.points);
  if (!std::isfinite(s.goal_W.x_W_m) || !std::isfinite(s.goal_W.y_W_m) || !std::isfinite(s.cost) ||
      !std::isfinite(s.length_m) || s.cost < 0.0 || s.length_m < 0.0) {
    return err(ErrorCode::kNonFinite, "path: non-finite or negative goal, cost or length");
  }
  if (enumBits(s.plan_error) > divnav_msg_PLAN_TIMEOUT) {
    return err(ErrorCode::kOutOfRange, "path: plan_error out of range");
  }
  for (const divnav_msg_PathPoint& p : points) {
    if (!std::isfinite(p.x_W_m) || !std::isfinite(p.y_W_m)) {
      return err(ErrorCode::kNonFinite, "path: non-finite waypoint");
    }
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.has_goal = s.has_goal;
  out.goal_is_object = s.goal_is_object;
  out.goal = {s.goal_W.x_W_m, s.goal_W.y_W_m};
  out.waypoints.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    out.waypoints[i] = {points[i].x_W_m, points[i].y_W_m};
  out.cost = s.cost;
  out.length_m = s.length_m;
  out.plan_error = static_cast<nav::PlanError>(enumBits(s.plan_error));
  return true;
}

Status MissionStatusCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  s_.target_index = m.target_index;
  s_.target_count = m.target_count;
  if (Status s = putStr(s_.instruction, m.instruction, "mission.instruction"); !s) return s;
  s_.state = static_cast<divnav_msg_MissionState>(m.state);
  s_.step = m.step;
  s_.distance_to_goal_m = m.distance_to_goal_m;
  s_.found = m.found;
  s_.finished = m.finished;
  s_.checked_resets = m.checked_resets;
  s_.validations = m.validations;
  s_.rejections = m.rejections;
  s_.approach_timeouts = m.approach_timeouts;
  s_.termination = static_cast<divnav_msg_TerminationReason>(m.termination);
  if (Status s = putStr(s_.termination_detail, m.termination_detail, "mission.termination_detail");
      !s) {
    return s;
  }
  return write(s_);
}

Expected<bool> MissionStatusCodec::decode(const Idl& s, Msg& out) {
  if (s.target_count < 0 || s.target_index < 0 || s.found < 0) {
    return err(ErrorCode::kOutOfRange, "mission status: negative count");
  }
  if (enumBits(s.state) > divnav_msg_MISSION_WAITING ||
      enumBits(s.termination) > divnav_msg_TERMINATION_NOT_UNDERSTOOD) {
    return err(ErrorCode::kOutOfRange, "mission status: state or termination out of range");
  }
  if (Status st = finiteScalar(s.distance_to_goal_m, "mission.distance_to_goal_m"); !st) return st;
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.target_index = s.target_index;
  out.target_count = s.target_count;
  out.instruction = getStr(s.instruction);
  out.state = static_cast<nav::MissionState>(enumBits(s.state));
  out.step = s.step;
  out.distance_to_goal_m = s.distance_to_goal_m;
  out.found = s.found;
  out.finished = s.finished;
  out.checked_resets = s.checked_resets;
  out.validations = s.validations;
  out.rejections = s.rejections;
  out.approach_timeouts = s.approach_timeouts;
  out.termination = static_cast<nav::TerminationReason>(enumBits(s.termination));
  out.termination_detail = getStr(s.termination_detail);
  return true;
}

Status GroundTruthCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.targets.size() > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "ground truth: more than kMaxQueries targets");
  }
  toHeader(m.header, s_.header);
  s_.episode_id = m.episode_id;
  s_.agent_x_m = m.agent_x_m;
  s_.agent_y_m = m.agent_y_m;
  s_.agent_yaw_rad = m.agent_yaw_rad;
  s_.path_length_m = m.path_length_m;
  targets_.resize(m.targets.size());
  for (std::size_t i = 0; i < m.targets.size(); ++i) {
    const GroundTruthTarget& t = m.targets[i];
    if (Status s = putStr(targets_[i].instruction, t.instruction, "gt.instruction"); !s) return s;
    if (Status s = putStr(targets_[i].kind, t.kind, "gt.kind"); !s) return s;
    targets_[i].instance_id = t.instance_id;
    for (int k = 0; k < 3; ++k) targets_[i].position_W[k] = t.position_W[k];
  }
  dds::lend(s_.targets, targets_);
  return write(s_);
}

Expected<bool> GroundTruthCodec::decode(const Idl& s, Msg& out) {
  for (Status st :
       {finiteScalar(s.agent_x_m, "gt.agent_x_m"), finiteScalar(s.agent_y_m, "gt.agent_y_m"),
        finiteScalar(s.agent_yaw_rad, "gt.agent_yaw_rad"),
        finiteScalar(s.path_length_m, "gt.path_length_m")}) {
    if (!st) return st;
  }
  fromHeader(s.header, out.header);
  out.episode_id = s.episode_id;
  out.agent_x_m = s.agent_x_m;
  out.agent_y_m = s.agent_y_m;
  out.agent_yaw_rad = s.agent_yaw_rad;
  out.path_length_m = s.path_length_m;
  const auto targets = dds::view(s.targets);
  out.targets.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (Status st = finite(std::span<const double>(targets[i].position_W, 3), "gt.position_W");
        !st) {
      return st;
    }
    out.targets[i].instruction = getStr(targets[i].instruction);
    out.targets[i].kind = getStr(targets[i].kind);
    out.targets[i].instance_id = targets[i].instance_id;
    for (int k = 0; k < 3; ++k) out.targets[i].position_W[k] = targets[i].position_W[k];
  }
  return true;
}

}  // namespace divnav::bridge
