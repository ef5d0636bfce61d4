#pragma once
/// @file mission_controller.hpp
/// The mission policy of one episode as a plain class (method.md sections 8-9,
/// docs/navigation.md "Driver loop"): one call per observation decides the agent's action. It
/// drives the MissionStateMachine over the episode's targets, plans with A* to the search goal or
/// to a detected object, follows the path with discrete actions, gates detections with the
/// consensus filter on S_comb, approaches (creeping the last steps, looking around at a partial
/// path end), faces the object, asks for validation (or, without validation, takes the approach
/// as FOUND), rejects the place on a negative verdict or a blocked approach, looks around at
/// reached search goals, asks for a reset of the searched map C when no candidate is left, and
/// plans around cells it got stuck in front of (artificial obstacles, per episode).
///
/// Who decides what:
/// - The select stage proposes a search goal (GoalSelector::select, CandidatesMsg::chosen_index).
/// - This class owns the exclusions of the query (nav::GoalExclusions: rejected places, visited
///   goals) and turns the proposal into the goal it drives to with GoalSelector::resolve() after
///   its state machine stepped, so a place rejected in this step is already excluded.
/// - The MissionStateMachine decides the state (search / approach / validate / found / give up).
/// - The caller (graph::MissionStage) only moves data: it converts messages to MissionStepInput,
///   waits for inputs, sends the instruction of a new target, the validation request (with the
///   frame it holds), the path and the status, and publishes the action.
///
/// No dataflow types, no logging: the output reports what happened (events) for the caller's
/// logs. NOT thread safe. After the first steps (buffers sized by the grid and the first paths)
/// step() does not allocate, except when the exclusions or the artificial obstacles grow beyond
/// their reserved room.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/grid_geometry.hpp"
#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/consensus_filter.hpp"
#include "divnav/nav/goal_selector.hpp"
#include "divnav/nav/mission_state_machine.hpp"
#include "divnav/nav/nav_candidate.hpp"
#include "divnav/nav/path.hpp"
#include "divnav/nav/path_follower.hpp"
#include "divnav/nav/plan_error.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {

/// The agent's discrete action of one step.
enum class MissionAction : std::uint8_t { kStop, kMoveForward, kTurnLeft, kTurnRight };

/// Ending a query whose instruction no explored place meets (issue 17, beyond the paper; off in
/// DIV-Nav as published, which searches to the step budget). Over the last `window_steps`
/// deciding steps of the query (the controller keeps their observed-cell counts and levels), the
/// query ends with kConstraintNotSatisfied when, searching, with no detection to approach:
///   - the instruction states a constraint (MissionStepInput::satisfaction is given) and at least
///     `min_steps` budgeted steps were spent on it;
///   - the map has stopped growing: the observed cells grew by less than `max_growth` (a
///     fraction) over the window (the robot has seen what it can reach; frontier segments at
///     the edge of what it saw never vanish entirely, so they are not the test);
///   - the evidence has settled: the level changed by at most `level_stability` over the window;
///   - no place has all of the instruction at once: level - peak >= `margin` (similarity units;
///     dataflow::SatisfactionEvidence).
/// The defaults were chosen on calibration houses that the evaluation does not use
/// (docs/evaluation.md "Beyond the paper").
struct UnsatisfiableConfig {
  bool enabled = false;
  float margin = 0.2f;
  int window_steps = 100;  ///< 1..kMaxWindowSteps.
  double max_growth = 0.02;
  float level_stability = 0.01f;
  int min_steps = 100;
  static constexpr int kMaxWindowSteps = 512;
  Status validate() const;
};

struct MissionControllerConfig {
  GridGeometry grid;
  /// The artificial obstacles are dilated by the navigable kernel of this radius (as the update
  /// stage dilates the occupied layer).
  double agent_radius_m = 0.18;
  /// False (OneMap, the no-validation ablation): FOUND once a detection that passed the
  /// consensus filter has been approached, without asking the validator.
  bool validate_before_found = true;
  MissionConfig mission;
  PlannerConfig planner;
  FollowerConfig follower;
  double consensus_top_percent = 5.0;
  /// Snap radius for plans to a detected object (objects stand on or in occupied cells).
  double object_snap_radius_m = 1.2;
  /// Approach arrival: the agent within this distance of the object (see MissionStageConfig).
  double object_reach_m = 0.5;
  double face_tolerance_deg = 20.0;  ///< Validating: turn until the object is this close to
                                     ///< the optical axis, then ask.
  int look_around_turns = 12;        ///< Turns at a reached search goal (and a partial path end).
  UnsatisfiableConfig unsatisfiable;

  /// The messages start with "mission: " (the stage's config is checked through this).
  Status validate() const;
};

/// One detection of the primary target in the current frame.
struct FrameDetection {
  bool has_position = false;  ///< False: no depth in the box (never used).
  double x_m = 0.0;           ///< Object centre in the world frame.
  double y_m = 0.0;
  double z_m = 0.0;
  float score = 0.0f;  ///< Detector confidence in [0, 1].
};

/// The exploration layers the planner and the consensus filter read, dense over the grid.
struct PlanningLayers {
  std::span<const std::uint8_t> navigable;
  std::span<const std::uint8_t> occupied;
  std::span<const std::uint8_t> observed;
};

struct MissionStepInput {
  Pose2D pose;
  /// The decomposition of the current target arrived (else: wait, turning in place).
  bool query_ready = false;
  /// The candidates and a complete S_comb of the current query arrived (else: wait).
  bool products_ready = false;
  std::span<const NavCandidate> candidates;  ///< The select stage's, this query.
  int chosen_index = -1;                     ///< Its choice (-1 or out of range: none).
  std::span<const float> s_comb;             ///< Dense over the grid (when products_ready).
  /// This frame's detections only (empty if the detections are of another frame). Indices into
  /// this span are what the output refers to (held_detection, ValidationOrder::detection).
  std::span<const FrameDetection> detections;
  /// The decomposition of the current target says it was not understood: the query ends at
  /// once (kNotUnderstood), without waiting for map products (none come).
  bool not_understood = false;
  /// The query stage's evidence for the current S_comb (an instruction with a stated
  /// constraint; absent otherwise): level and peak as in dataflow::SatisfactionEvidence.
  struct Satisfaction {
    float level = 0.0f;
    float peak = 0.0f;
  };
  std::optional<Satisfaction> satisfaction;
};

/// What the held view (the latest frame with the approached object in it) should become.
enum class HeldFrameChange : std::uint8_t {
  kKeep,     ///< No change.
  kHold,     ///< Hold this frame, with the box of detection held_detection.
  kRelease,  ///< Nothing approached any more.
};

struct ValidationOrder {
  std::uint32_t request_id = 0;
  double x_m = 0.0;  ///< The candidate object (world).
  double y_m = 0.0;
  double z_m = 0.0;
  /// This frame's detection of the object (its box), or -1: use the held frame, or without one
  /// the projection of a box around the point.
  int detection = -1;
};

/// The plan made in this step (at most one), for the path topic.
struct PlanReport {
  Waypoint goal;
  bool is_object = false;
  PlanError error = PlanError::kNone;  ///< kNone: waypoints() / path() hold the new path.
};

/// What happened in a step, for logs (no decisions depend on these).
struct MissionEvents {
  bool detection_passed = false;    ///< A detection passed the consensus filter: approach target().
  bool approach_blocked = false;    ///< The object cannot be reached; its place is rejected next.
  bool search_reset = false;        ///< No candidate left: C reset requested (checkedResets()).
  bool obstacle_added = false;      ///< Stuck: an artificial obstacle added (obstacleCount()).
  bool plan_failed = false;         ///< plan holds the error (planFailures() counts them).
  Status consensus = Status::ok();  ///< The threshold could not be recomputed (the old stays).
};

struct MissionStepOutput {
  MissionAction action = MissionAction::kStop;
  /// For the status of this frame (kWaiting: the frame was not used, kComplete: all done).
  MissionState state = MissionState::kWaiting;
  double distance_m = -1.0;  ///< To the goal or the object, -1 if none.
  TerminationReason termination = TerminationReason::kNone;  ///< kTerminatedNotFound only.
  /// Searching: the candidate driven to (GoalSelector::resolve() under the exclusions after this
  /// step), -1 if none or not searching.
  int search_goal = -1;
  /// A new target started (targetIndex()): send its instruction; the inputs of the previous
  /// target are void (the next steps wait until the new query's products arrive).
  bool target_started = false;
  HeldFrameChange held = HeldFrameChange::kKeep;
  int held_detection = -1;
  std::optional<PlanReport> plan;
  std::optional<ValidationOrder> validation;  ///< Send this request now.
  MissionEvents events;
};

class MissionController {
 public:
  /// The config is checked by begin() (an invalid one is an error there, nothing runs).
  explicit MissionController(const MissionControllerConfig& config);
  const MissionControllerConfig& config() const noexcept { return config_; }

  /// Starts an episode of target_count targets (target 0; the caller sends its instruction).
  /// kInvalidArgument if the config is invalid or target_count is not in 1..16.
  Status begin(int target_count);

  /// New exploration layers (copied): the planner's map becomes N and occupied plus the
  /// artificial obstacles, the next step replans and recomputes the consensus threshold.
  /// kSizeMismatch (nothing changes) if a layer is not dense over the grid; an error of the
  /// planner leaves the previous planner map (the layers are taken all the same).
  Status setMap(const PlanningLayers& layers);
  /// S_comb changed since the last step: the next deciding step recomputes the threshold.
  void combinedChanged() noexcept { consensus_dirty_ = true; }
  /// The validator's answer (any time between steps; the newest wins until a step uses it).
  void receiveVerdict(const ValidationVerdict& verdict) noexcept { verdict_ = verdict; }

  /// One observation: the action and what to send. kInvalidArgument (nothing changes) before
  /// begin(), for a non-finite pose, or an S_comb that is not dense over the grid while
  /// products_ready; the caller then stops the robot (standStill()).
  Expected<MissionStepOutput> step(const MissionStepInput& in);
  /// A frame the caller does not decide on (its products did not arrive in time): kStop, state
  /// kWaiting, remembered as the last action (for the stuck test).
  MissionStepOutput standStill() noexcept;

  const MissionStateMachine& machine() const noexcept { return machine_; }
  const GoalExclusions& exclusions() const noexcept { return exclusions_; }
  bool finished() const noexcept { return finished_; }
  int targetIndex() const noexcept { return target_index_; }
  int found() const noexcept { return found_; }
  std::uint64_t rejections() const noexcept { return rejections_; }
  /// C resets asked for in this query (the actions' search epoch).
  std::uint32_t checkedResets() const noexcept { return checked_resets_; }
  /// The request id of the newest validation order.
  std::uint32_t requestId() const noexcept { return request_id_; }
  /// Approaching / validating: the object (refined by newer sightings) and its height.
  const Waypoint& target() const noexcept { return target_; }
  double targetZ() const noexcept { return target_z_; }
  bool hasMap() const noexcept { return have_map_; }
  std::size_t obstacleCount() const noexcept { return artificial_obstacles_.size(); }
  std::uint64_t planFailures() const noexcept { return plan_failures_; }
  /// Deciding steps of this query so far (the unsatisfiable test's window counts them).
  int decidingSteps() const noexcept { return deciding_steps_; }
  /// Observed cells of the newest layers.
  std::size_t observedCells() const noexcept { return observed_cells_; }
  const Pose2D& pose() const noexcept { return pose_; }
  /// The path of the newest successful plan.
  const std::vector<Waypoint>& waypoints() const noexcept { return waypoints_; }
  const Path& path() const noexcept { return path_; }

  static constexpr int kMaxTargets = 16;
  /// Steps taken from a path end within reach of the object towards it (agent not yet within).
  static constexpr int kMaxCreepSteps = 6;
  static constexpr std::size_t kMaxArtificialObstacles = 256;

 private:
  void startTarget(int index) noexcept;
  MissionStepOutput finish(MissionAction action, MissionState state) noexcept;
  Status checkInput(const MissionStepInput& in) const;
  void projectDetections(const MissionStepInput& in);
  /// The detection of the input within 0.75 m of the target, or -1.
  int targetDetection(std::span<const FrameDetection> detections) const noexcept;
  MissionAction followTo(const Waypoint& goal, bool is_object, MissionStepOutput& out,
                         bool& blocked, bool& arrived);
  /// The turn towards p, or nothing when p is within half a turn step of the heading.
  std::optional<MissionAction> turnToFace(const Waypoint& p) const noexcept;
  /// The planner's map: the layers' N and occupied plus the artificial obstacles.
  Status setPlannerMap();
  /// Counts forward actions that did not move the agent; after more than 5 (OneMap) the cell
  /// ahead becomes an artificial obstacle for the rest of the episode and the path is replanned.
  void noteStuck(MissionStepOutput& out);

  MissionControllerConfig config_;
  MissionStateMachine machine_;
  AStarPlanner planner_;  ///< Snap radius: max(planner, object_snap_radius_m).
  PathFollower follower_;
  ConsensusFilter consensus_;
  GoalExclusions exclusions_;

  // Per episode.
  bool started_ = false;
  bool finished_ = false;
  bool next_pending_ = false;  ///< FOUND / TNF reported: move on at the next observation.
  int target_index_ = -1;
  int found_ = 0;
  std::uint64_t rejections_ = 0;
  std::uint64_t plan_failures_ = 0;
  Pose2D pose_;

  // The map (copies of the newest layers).
  bool have_map_ = false;
  bool have_layers_ = false;
  std::size_t observed_cells_ = 0;
  std::vector<std::uint8_t> navigable_, occupied_, observed_;
  std::vector<std::uint8_t> planner_navigable_, planner_occupied_;  ///< With the obstacles.
  bool consensus_dirty_ = false;

  // Per query.
  std::uint32_t checked_resets_ = 0;
  int deciding_steps_ = 0;
  /// Per deciding step of the query (a ring of kMaxWindowSteps + 1): observed cells and level.
  struct WindowEntry {
    std::size_t observed = 0;
    float level = 0.0f;
    bool has_level = false;
  };
  std::array<WindowEntry, UnsatisfiableConfig::kMaxWindowSteps + 1> window_{};
  std::optional<ValidationVerdict> verdict_;
  bool request_open_ = false;  ///< Validating: the request is still to be sent (after facing).
  std::uint32_t request_id_ = 0;
  Waypoint target_;
  double target_z_ = 0.5;
  bool approach_blocked_ = false;
  bool arrived_ = false;
  int look_turns_ = 0;
  int creep_steps_ = 0;
  std::vector<MapDetection> map_detections_;
  std::vector<double> detection_z_;

  // Stuck handling (per episode: the obstacles are physical).
  std::vector<CellIndex> artificial_obstacles_;
  Pose2D last_pose_;
  MissionAction last_action_ = MissionAction::kStop;
  int stuck_steps_ = 0;

  // Planning state.
  std::optional<Waypoint> planned_goal_;
  bool planned_is_object_ = false;
  Path path_;
  std::vector<Waypoint> waypoints_;
  std::uint64_t planned_map_seq_ = 0;
  std::uint64_t map_seq_ = 0;
};

}  // namespace divnav::nav
