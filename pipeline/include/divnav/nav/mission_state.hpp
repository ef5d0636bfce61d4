#pragma once
/// @file mission_state.hpp
/// The states of one query's search and why a search gave up: what the mission reports (the
/// MissionStatus topic carries them as IDL enums; names only in logs, JSON and on screen).

#include <cstdint>

namespace divnav::nav {

enum class MissionState : std::uint8_t {
  kIdle,  ///< Before begin().
  kSearching,
  kApproaching,
  kValidating,
  kFound,
  kTerminatedNotFound,
  kComplete,  ///< After the last query.
  /// Reported by the mission stage alone (the state machine never enters it): the frame was not
  /// used, the stage waits for the decomposition or for the frame's map products.
  kWaiting,
};

/// Name for logs and JSON ("terminated_not_found").
const char* missionStateName(MissionState state) noexcept;

enum class TerminationReason : std::uint8_t {
  kNone,
  kNoCandidates,     ///< Budget spent while searching with no eligible candidate.
  kStepBudget,       ///< Budget spent while searching with candidates left.
  kApproachTimeout,  ///< Budget spent while approaching a detection.
  /// Issue 17 (beyond the paper): the explored map has no place that meets the stated
  /// constraint ("not_found: constraint not satisfied"), decided before the budget ran out.
  kConstraintNotSatisfied,
  /// The decomposer found nothing to search for (Decomposition::understood is false).
  kNotUnderstood,
};
/// Name for logs and JSON ("step_budget"; "none" for kNone).
const char* terminationReasonName(TerminationReason reason) noexcept;

}  // namespace divnav::nav
