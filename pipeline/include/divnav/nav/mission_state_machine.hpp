#pragma once
/// @file mission_state_machine.hpp
/// The per-query search logic of DIV-Nav as a pure state machine, driven one agent step at a time
/// by plain structs, so the DDS mission stage and the simulator loop run the same logic.
///
/// States of one query:
///   kSearching   --passing detection-->           kApproaching (target = the detection)
///   kSearching   --no candidate for patience steps--> kSearching, no_goal_reset (OneMap: reset
///                the searched map C and search on)
///   kSearching   --step budget spent-->           kTerminatedNotFound
///   kApproaching --within approach_radius_m-->    kValidating (a validation request is issued)
///                (the target may be refined by newer sightings while approaching)
///   kApproaching --blocked or approach timeout--> kSearching (place rejected)
///   kValidating  --verdict confirmed-->           kFound (call FOUND)
///   kValidating  --verdict rejected or timeout--> kSearching (place rejected)
///   kSearching   --give_up (driver)-->            kTerminatedNotFound (its reason)
/// kFound and kTerminatedNotFound end a query; nextQuery() starts the next one (or kComplete).
/// A detection passes if its detector score >= min_detector_score, its cell's S_comb >= the
/// consensus threshold of the input, and it is not within rejected_radius_m of a rejected place.
/// Among passing detections the one with the highest S_comb is approached.
/// A rejected place is reported once (MissionOutput::mark_searched) so the driver can exclude it
/// from the search goals (MissionController: GoalExclusions; a driver owning the GoalSelector may
/// blacklist it there); detections near it are ignored for the rest of the query.
/// Step budget: steps in kSearching and kApproaching count; steps in kValidating do not (the agent
/// waits for the validator). The budget is the only way a search gives up (as OneMap, whose search
/// ends at its step limit); the termination reason says where it ran out: searching with
/// candidates left (kStepBudget), searching with none left even after resetting C
/// (kNoCandidates), or approaching a detection that was never reached (kApproachTimeout).
/// C is per query: after begin() / nextQuery(), resetPending() is true until the first step of
/// the new query, whose output also reports reset_checked. The map owner calls
/// BeliefMap::resetChecked() and the driver resets its GoalSelector once, before computing the
/// candidates of that first step (a driver that waits for the flag plans one step on stale C).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/map/grid_geometry.hpp"
#include "divnav/nav/mission_state.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {

/// An object detection projected into the map.
struct MapDetection {
  CellIndex cell;    ///< Cell of the detected object.
  double x_m = 0.0;  ///< World position of the object.
  double y_m = 0.0;
  float detector_score = 0.0f;  ///< Detector confidence in [0, 1].
  float s_comb = 0.0f;          ///< S_comb at the cell (without the +1 offset).
};

struct ValidationVerdict {
  std::uint32_t request_id = 0;  ///< From MissionOutput::validation_request_id.
  bool confirmed = false;        ///< Primary target present AND spatial constraint holds.
};

struct MissionInput {
  Pose2D pose;
  int candidate_count = 0;  ///< Eligible navigation candidates (after blacklisting).
  std::span<const MapDetection> detections;
  std::optional<float> consensus_threshold;  ///< From ConsensusFilter; none: nothing passes.
  bool approach_blocked = false;             ///< The planner cannot reach the approach target.
  /// The driver reached the closest reachable point to the approach target (e.g. the end of a
  /// path to an object in the middle of a table): counts as arrival like approach_radius_m.
  bool arrived = false;
  /// Approaching: a newer sighting of the approached object (the driver matches it, e.g. by
  /// distance). It replaces the target before the arrival test: a position seen from close by is
  /// more accurate than the far first sighting. Ignored in other states or if not finite.
  std::optional<Waypoint> refined_target;
  std::optional<ValidationVerdict> verdict;  ///< The validator's answer, when it arrives.
  /// The driver decided the query cannot be met (issue 17): kConstraintNotSatisfied or
  /// kNotUnderstood. Searching only (an approach in progress is finished first): the query ends
  /// at once in kTerminatedNotFound with this reason. Other values are ignored.
  std::optional<TerminationReason> give_up;
};

struct MissionOutput {
  MissionState state = MissionState::kIdle;
  int query_index = -1;
  int steps_in_query = 0;      ///< Budgeted steps so far.
  bool reset_checked = false;  ///< First step of a query: reset C now.
  /// No eligible candidate for no_candidate_patience searching steps: reset C now and search on
  /// (OneMap's reset_checked_map when no navigation goal remains).
  bool no_goal_reset = false;
  bool has_target = false;  ///< Approaching / validating this object.
  Waypoint target;
  bool request_validation = false;  ///< Send a validation request now.
  std::uint32_t validation_request_id = 0;
  bool call_found = false;     ///< Call FOUND now (validator confirmed).
  bool mark_searched = false;  ///< A place was rejected in this step.
  Waypoint searched_place;
  double searched_radius_m = 0.0;
  TerminationReason termination = TerminationReason::kNone;
};

struct MissionConfig {
  double approach_radius_m = 0.5;
  int step_budget = 500;  ///< Budgeted steps per query.
  /// Consecutive searching steps without an eligible candidate before C is reset (the candidates
  /// of a reset arrive a tick or two later).
  int no_candidate_patience = 3;
  int approach_timeout_steps = 150;
  int validation_timeout_steps = 30;
  float min_detector_score = 0.5f;
  double rejected_radius_m = 1.0;
  bool continue_after_not_found = true;  ///< nextQuery() after kTerminatedNotFound allowed.

  static constexpr int kMaxRejected = 64;  ///< Oldest rejected places are forgotten beyond this.

  Status validate() const;
  std::string describe() const;
};

/// NOT thread safe. Fixed-size state: step() does not allocate.
class MissionStateMachine {
 public:
  /// The config is checked by begin() (an invalid one is an error there, nothing runs).
  explicit MissionStateMachine(MissionConfig config = {});
  const MissionConfig& config() const noexcept { return config_; }

  /// Starts a mission of query_count queries (query 0 in kSearching). kInvalidArgument if < 1 or
  /// the config is invalid (MissionConfig::validate()'s message).
  Status begin(int query_count);
  /// One agent step. kInvalidArgument for a non-finite pose or a negative candidate count
  /// (nothing changes). In kIdle, kFound, kTerminatedNotFound and kComplete nothing changes.
  Expected<MissionOutput> step(const MissionInput& input) noexcept;
  /// From kFound (or kTerminatedNotFound if continue_after_not_found) to the next query's
  /// kSearching, or kComplete after the last. kInvalidArgument in any other state.
  Status nextQuery();
  /// Ends the mission now (e.g. a wrong FOUND under the MultiON protocol): kComplete.
  void abort() noexcept { state_ = MissionState::kComplete; }

  MissionState state() const noexcept { return state_; }
  int queryIndex() const noexcept { return query_index_; }
  int queryCount() const noexcept { return query_count_; }
  int stepsInQuery() const noexcept { return steps_; }
  TerminationReason termination() const noexcept { return termination_; }
  int rejectedCount() const noexcept { return rejected_count_; }
  /// This query's C resets (no_goal_reset) and approaches given up at approach_timeout_steps.
  int checkedResets() const noexcept { return checked_resets_; }
  int approachTimeouts() const noexcept { return approach_timeouts_; }
  /// True from begin() / nextQuery() until the first step() of the new query.
  bool resetPending() const noexcept { return pending_reset_; }

 private:
  void startQuery(int index) noexcept;
  void reject(MissionOutput& out) noexcept;
  bool nearRejected(double x_m, double y_m) const noexcept;
  void fill(MissionOutput& out) const noexcept;

  MissionConfig config_;
  MissionState state_ = MissionState::kIdle;
  int query_count_ = 0;
  int query_index_ = -1;
  int steps_ = 0;
  int no_candidate_steps_ = 0;
  int phase_steps_ = 0;  ///< Steps in kApproaching or kValidating.
  bool pending_reset_ = false;
  Waypoint target_;
  std::uint32_t request_id_ = 0;
  TerminationReason termination_ = TerminationReason::kNone;
  std::array<Waypoint, MissionConfig::kMaxRejected> rejected_{};
  int rejected_count_ = 0;
  int rejected_next_ = 0;
  int checked_resets_ = 0;
  int approach_timeouts_ = 0;
};

}  // namespace divnav::nav
