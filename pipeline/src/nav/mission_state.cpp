#include "divnav/nav/mission_state.hpp"

namespace divnav::nav {

const char* missionStateName(MissionState state) noexcept {
  switch (state) {
    case MissionState::kIdle:
      return "idle";
    case MissionState::kSearching:
      return "searching";
    case MissionState::kApproaching:
      return "approaching";
    case MissionState::kValidating:
      return "validating";
    case MissionState::kFound:
      return "found";
    case MissionState::kTerminatedNotFound:
      return "terminated_not_found";
    case MissionState::kComplete:
      return "complete";
    case MissionState::kWaiting:
      return "waiting";
  }
  return "unknown";
}

const char* terminationReasonName(TerminationReason reason) noexcept {
  switch (reason) {
    case TerminationReason::kNone:
      return "none";
    case TerminationReason::kNoCandidates:
      return "no_candidates";
    case TerminationReason::kStepBudget:
      return "step_budget";
    case TerminationReason::kApproachTimeout:
      return "approach_timeout";
    case TerminationReason::kConstraintNotSatisfied:
      return "constraint_not_satisfied";
    case TerminationReason::kNotUnderstood:
      return "not_understood";
  }
  return "unknown";
}

}  // namespace divnav::nav
