#include "divnav/nav/mission_state_machine.hpp"

#include <cmath>
#include <sstream>

namespace divnav::nav {

Status MissionConfig::validate() const {
  auto nonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonNegative(approach_radius_m) || !nonNegative(rejected_radius_m) ||
      !std::isfinite(min_detector_score)) {
    return {ErrorCode::kInvalidArgument,
            "mission radii must be finite and >= 0, min_detector_score finite"};
  }
  if (step_budget < 1 || no_candidate_patience < 1 || approach_timeout_steps < 1 ||
      validation_timeout_steps < 1) {
    return {ErrorCode::kInvalidArgument, "mission budgets and timeouts must be >= 1 step"};
  }
  return Status::ok();
}

std::string MissionConfig::describe() const {
  std::ostringstream s;
  s << "mission: approach " << approach_radius_m << " m, budget " << step_budget
    << " steps/query, no-candidate patience " << no_candidate_patience << ", approach timeout "
    << approach_timeout_steps << ", validation timeout " << validation_timeout_steps
    << ", detector >= " << min_detector_score << ", rejected radius " << rejected_radius_m << " m";
  return s.str();
}

MissionStateMachine::MissionStateMachine(MissionConfig config) : config_(config) {}

Status MissionStateMachine::begin(int query_count) {
  if (Status s = config_.validate(); !s) return s;
  if (query_count < 1) {
    return {ErrorCode::kInvalidArgument, "a mission needs at least one query"};
  }
  query_count_ = query_count;
  request_id_ = 0;
  startQuery(0);
  return Status::ok();
}

void MissionStateMachine::startQuery(int index) noexcept {
  query_index_ = index;
  state_ = MissionState::kSearching;
  steps_ = 0;
  no_candidate_steps_ = 0;
  phase_steps_ = 0;
  pending_reset_ = true;
  termination_ = TerminationReason::kNone;
  rejected_count_ = 0;
  rejected_next_ = 0;
  checked_resets_ = 0;
  approach_timeouts_ = 0;
}

Status MissionStateMachine::nextQuery() {
  const bool ended =
      state_ == MissionState::kFound ||
      (state_ == MissionState::kTerminatedNotFound && config_.continue_after_not_found);
  if (!ended) {
    return {ErrorCode::kInvalidArgument,
            std::string("nextQuery() in state ") + missionStateName(state_) +
                " (allowed after found, or not found if continue_after_not_found)"};
  }
  if (query_index_ + 1 >= query_count_) {
    state_ = MissionState::kComplete;
  } else {
    startQuery(query_index_ + 1);
  }
  return Status::ok();
}

bool MissionStateMachine::nearRejected(double x_m, double y_m) const noexcept {
  for (int k = 0; k < rejected_count_; ++k) {
    if (distanceM(x_m, y_m, rejected_[k].x_m, rejected_[k].y_m) <= config_.rejected_radius_m) {
      return true;
    }
  }
  return false;
}

void MissionStateMachine::reject(MissionOutput& out) noexcept {
  rejected_[rejected_next_] = target_;
  rejected_next_ = (rejected_next_ + 1) % MissionConfig::kMaxRejected;
  if (rejected_count_ < MissionConfig::kMaxRejected) ++rejected_count_;
  out.mark_searched = true;
  out.searched_place = target_;
  out.searched_radius_m = config_.rejected_radius_m;
  state_ = MissionState::kSearching;
  phase_steps_ = 0;
  no_candidate_steps_ = 0;
}

void MissionStateMachine::fill(MissionOutput& out) const noexcept {
  out.state = state_;
  out.query_index = query_index_;
  out.steps_in_query = steps_;
  out.termination = termination_;
  out.has_target = state_ == MissionState::kApproaching || state_ == MissionState::kValidating ||
                   state_ == MissionState::kFound;
  if (out.has_target) out.target = target_;
  out.validation_request_id = request_id_;
}

Expected<MissionOutput> MissionStateMachine::step(const MissionInput& in) noexcept {
  if (!in.pose.isFinite()) return Status{ErrorCode::kInvalidArgument, "pose is not finite"};
  if (in.candidate_count < 0) {
    return Status{ErrorCode::kInvalidArgument, "candidate_count must be >= 0"};
  }
  MissionOutput out;
  if (state_ != MissionState::kSearching && state_ != MissionState::kApproaching &&
      state_ != MissionState::kValidating) {
    fill(out);
    return out;
  }
  out.reset_checked = pending_reset_;
  pending_reset_ = false;

  if (state_ == MissionState::kSearching && in.give_up &&
      (*in.give_up == TerminationReason::kConstraintNotSatisfied ||
       *in.give_up == TerminationReason::kNotUnderstood)) {
    termination_ = *in.give_up;
    state_ = MissionState::kTerminatedNotFound;
    fill(out);
    return out;
  }
  if (state_ == MissionState::kSearching) {
    ++steps_;
    const MapDetection* best = nullptr;
    if (in.consensus_threshold) {
      for (const MapDetection& d : in.detections) {
        if (!std::isfinite(d.x_m) || !std::isfinite(d.y_m) || !std::isfinite(d.s_comb) ||
            !(d.detector_score >= config_.min_detector_score) ||
            !(d.s_comb >= *in.consensus_threshold) || nearRejected(d.x_m, d.y_m)) {
          continue;
        }
        if (!best || d.s_comb > best->s_comb) best = &d;
      }
    }
    if (best) {
      target_ = {best->x_m, best->y_m};
      state_ = MissionState::kApproaching;
      phase_steps_ = 0;
      no_candidate_steps_ = 0;
    } else {
      no_candidate_steps_ = in.candidate_count == 0 ? no_candidate_steps_ + 1 : 0;
      if (no_candidate_steps_ >= config_.no_candidate_patience) {
        // No goal left: everything explored is searched. OneMap resets C and searches on, so
        // the explored places become cluster candidates again.
        out.no_goal_reset = true;
        ++checked_resets_;
        no_candidate_steps_ = 0;
      }
    }
  } else if (state_ == MissionState::kApproaching) {
    ++steps_;
    ++phase_steps_;
  } else {
    ++phase_steps_;
  }

  // Approaching (also right after a detection in this step): arrive, or give up on the target.
  if (state_ == MissionState::kApproaching) {
    if (in.refined_target && std::isfinite(in.refined_target->x_m) &&
        std::isfinite(in.refined_target->y_m) && phase_steps_ > 0) {
      target_ = *in.refined_target;
    }
    const double d = distanceM(in.pose.x_m, in.pose.y_m, target_.x_m, target_.y_m);
    if (d <= config_.approach_radius_m || in.arrived) {
      state_ = MissionState::kValidating;
      phase_steps_ = 0;
      ++request_id_;
      out.request_validation = true;
    } else if (in.approach_blocked || phase_steps_ >= config_.approach_timeout_steps) {
      if (!in.approach_blocked) ++approach_timeouts_;
      reject(out);
    }
  } else if (state_ == MissionState::kValidating && !out.request_validation) {
    if (in.verdict && in.verdict->request_id == request_id_) {
      if (in.verdict->confirmed) {
        state_ = MissionState::kFound;
        out.call_found = true;
      } else {
        reject(out);
      }
    } else if (phase_steps_ >= config_.validation_timeout_steps) {
      reject(out);
    }
  }

  // Budget (checked last, so an arrival in the final budgeted step is still validated).
  if ((state_ == MissionState::kSearching || state_ == MissionState::kApproaching) &&
      steps_ >= config_.step_budget) {
    termination_ = state_ == MissionState::kApproaching ? TerminationReason::kApproachTimeout
                   : in.candidate_count == 0            ? TerminationReason::kNoCandidates
                                                        : TerminationReason::kStepBudget;
    state_ = MissionState::kTerminatedNotFound;
  }
  fill(out);
  return out;
}

}  // namespace divnav::nav
