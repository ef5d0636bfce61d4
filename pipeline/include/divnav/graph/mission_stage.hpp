#pragma once
/// @file mission_stage.hpp
/// The multi-object mission (method.md sections 8-9, docs/navigation.md "Driver loop"): owns the
/// episode's instructions in order, asks for each one's decomposition, and drives the agent one
/// step per observation: plans with A* to the select stage's goal (or to a detected object),
/// follows the path with discrete actions, gates detections with the consensus filter on S_comb,
/// approaches, faces the object, asks for validation, calls FOUND on confirmation, otherwise
/// rejects the place and keeps searching; when no candidate is left it asks the map owner to
/// reset the searched map C (MissionStatusMsg::checked_resets) and searches on, as OneMap; gives
/// up on a target only when the per-target step budget is spent.
///
/// Inputs: query_set, candidates, exploration_layers (N and occupied for planning), combined_map
/// windows (S_comb, for the consensus threshold), detections, observation (pose and the frame for
/// validation), validation_result. Outputs: instruction, action (exactly one per observation),
/// validation_request, path, mission_status (one per observation).
///
/// Methods:
/// - kDivNav: the full query set Q of the decomposition, and LVLM validation before FOUND.
/// - kOneMap (the paper's baseline, "OneMap provided with the primary target via our
///   decomposition module"): the instruction goes out with QueryScope::kPrimary, so the decompose
///   stage answers with Q = {T_hat} (S_comb = S_T_hat); no validation (OneMap has none): FOUND
///   once a detection that passed the consensus filter has been approached.
///
/// Rejected places are not written into the map's searched layer C (the update stage owns it):
/// the mission keeps them, ignores candidates within the rejection radius and chooses the best
/// remaining candidate when the select stage's choice is one of them.
///
/// No ground truth: the stage never reads sim_ground_truth. Whether a FOUND was right is decided
/// by the evaluation, which under the MultiON protocol stops the episode.

#include <optional>
#include <string>
#include <vector>

#include "divnav/dataflow/action_msg.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/detections_msg.hpp"
#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/layers_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/mission_status_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/path_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/dataflow/validation_msgs.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/consensus_filter.hpp"
#include "divnav/nav/mission_state_machine.hpp"
#include "divnav/nav/path_follower.hpp"

namespace divnav::graph {

class StageRegistry;

enum class MissionMethod { kDivNav, kOneMap };
const char* missionMethodName(MissionMethod method) noexcept;
std::optional<MissionMethod> missionMethodFromName(std::string_view name) noexcept;

struct MissionStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  std::vector<std::string> instructions;  ///< The episode's targets, in order (1..16).
  MissionMethod method = MissionMethod::kDivNav;
  /// kDivNav ablations (kOneMap always queries kPrimary and never validates): the query scope of
  /// the instructions (kStated: without the inferred/implied targets), and validation before
  /// FOUND (false: FOUND at the approached detection, as the baseline).
  QueryScope query_scope = QueryScope::kAll;
  bool validation = true;
  nav::MissionConfig mission;
  nav::PlannerConfig planner;
  nav::FollowerConfig follower;
  double consensus_top_percent = 5.0;  ///< The paper (OneMap: 1).
  /// Snap radius for plans to a detected object (objects stand on or in occupied cells).
  double object_snap_radius_m = 1.2;
  /// Approaching: arrival when the agent is within this distance of the object (the success
  /// radius; a larger value made FOUNDs land 0.5-1 m away, which the evaluation counts as false
  /// positives). At a path end within reach the agent steps on towards the object (at most
  /// kMaxCreepSteps) until it is within reach itself. The approached position is refined
  /// by every newer sighting; a path end further away is a partial path (the map has not opened
  /// a way yet): look around there, replan, and give up after look_around_turns.
  double object_reach_m = 0.5;
  double face_tolerance_deg = 20.0;  ///< Before validating, turn until the object is this close
                                     ///< to the optical axis.
  double box_half_size_m = 0.2;  ///< Projected box around the object when no detection box fits.
  /// At a reached search goal: turn this many steps (look around), then treat the goal as
  /// visited (ignored for the rest of the query) so the search moves on.
  int look_around_turns = 12;

  Status validate() const;
};

class MissionStage final : public dataflow::Stage {
 public:
  MissionStage(std::string name, const MissionStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;

  const nav::MissionStateMachine& machine() const noexcept { return machine_; }
  bool finished() const noexcept { return finished_; }
  int targetIndex() const noexcept { return target_index_; }
  std::uint64_t queryId() const noexcept { return query_id_; }
  std::uint64_t validationsSent() const noexcept { return validations_sent_; }
  std::uint64_t rejections() const noexcept { return rejections_; }
  const std::vector<float>& combined() const noexcept { return s_comb_; }

 private:
  struct Rejected {
    nav::Waypoint place;
    double radius_m = 0.0;
  };

  void drainInputs();
  /// Released by input: whether the products of `frame` (or newer) are all here.
  bool inputsReadyFor(const dataflow::MsgHeader& frame) const noexcept;
  void onObservation(const dataflow::MessageRef<dataflow::ObservationMsg>& ref);
  void sendInstruction(const std::string& text);
  void startTarget(int index);
  void publishAction(dataflow::ActionKind kind, const dataflow::MsgHeader& h);
  /// `termination`: why the target was given up (state kTerminatedNotFound), else kNone.
  void publishStatus(const dataflow::MsgHeader& h, nav::MissionState state, double distance,
                     nav::TerminationReason termination = nav::TerminationReason::kNone);
  void publishPath(const dataflow::MsgHeader& h, const std::optional<nav::Waypoint>& goal,
                   bool is_object, const nav::PlanResult* plan);
  bool nearRejected(double x_m, double y_m) const noexcept;
  bool excluded(double x_m, double y_m) const noexcept;  ///< Rejected or visited.
  void sendValidation(const dataflow::ObservationMsg& obs);
  dataflow::ActionKind followTo(const nav::Waypoint& goal, bool is_object,
                                const dataflow::MsgHeader& h, bool& blocked, bool& arrived);
  /// The turn towards p, or nothing when p is within half a turn step of the heading.
  std::optional<dataflow::ActionKind> turnToFace(const nav::Waypoint& p) const;
  /// The planner's map: the layers' N and occupied plus the artificial obstacles.
  Status setPlannerMap();
  /// Counts forward actions that did not move the agent; after more than 5 (OneMap) the cell
  /// ahead becomes an artificial obstacle for the rest of the episode and the path is replanned.
  void noteStuck();

  MissionStageConfig config_;
  nav::MissionStateMachine machine_;
  nav::AStarPlanner planner_;  ///< Snap radius: max(planner, object_snap_radius_m).
  nav::PathFollower follower_;
  nav::ConsensusFilter consensus_;

  dataflow::Subscription<dataflow::QuerySetMsg> query_in_;
  dataflow::Subscription<dataflow::CandidatesMsg> candidates_in_;
  dataflow::Subscription<dataflow::LayersMsg> layers_in_;
  dataflow::Subscription<dataflow::MapWindowMsg> combined_in_;
  dataflow::Subscription<dataflow::DetectionsMsg> detections_in_;
  dataflow::Subscription<dataflow::ObservationMsg> observation_in_;
  dataflow::Subscription<dataflow::ValidationResultMsg> verdict_in_;
  dataflow::Publisher<dataflow::InstructionMsg> instruction_out_;
  dataflow::Publisher<dataflow::ActionMsg> action_out_;
  dataflow::Publisher<dataflow::ValidationRequestMsg> validation_out_;
  dataflow::Publisher<dataflow::PathMsg> path_out_;
  dataflow::Publisher<dataflow::MissionStatusMsg> status_out_;

  // Per episode.
  bool started_ = false;
  bool finished_ = false;
  int target_index_ = -1;
  int found_ = 0;
  std::uint64_t query_id_ = 0;  ///< Last instruction sent.
  std::uint64_t action_id_ = 0;
  std::uint64_t global_step_ = 0;
  bool next_pending_ = false;  ///< FOUND / TNF reported: move on at the next observation.
  std::uint64_t validations_sent_ = 0;
  std::uint64_t rejections_ = 0;

  // Per query.
  bool query_ready_ = false;  ///< The query set of query_id_ arrived.
  Decomposition decomposition_;
  std::string instruction_;
  bool s_comb_complete_ = false;
  bool consensus_dirty_ = false;
  std::vector<float> s_comb_;
  dataflow::MessageRef<dataflow::LayersMsg> layers_;
  bool have_map_ = false;
  dataflow::MessageRef<dataflow::CandidatesMsg> candidates_;
  dataflow::MessageRef<dataflow::DetectionsMsg> detections_;
  std::vector<nav::MapDetection> map_detections_;
  std::vector<double> detection_z_;
  std::vector<Rejected> rejected_;
  /// The latest frame in which the approached object was detected (a low object leaves the
  /// view when the robot is close: validation then uses this frame).
  struct HeldView {
    dataflow::MessageRef<dataflow::ObservationMsg> frame;  ///< Held by reference, not copied.
    PixelBox box;
  };
  HeldView held_;
  /// The detection of the current frame within 0.75 m of the target (nullptr if none).
  const dataflow::DetectionItem* targetDetection(const dataflow::ObservationMsg& obs) const;
  std::vector<nav::Waypoint> visited_;  ///< Search goals reached and looked around at.
  std::uint32_t checked_resets_ = 0;    ///< C resets asked for in this query (in the status).
  int look_turns_ = 0;
  /// Steps taken from a path end within reach of the object towards it (agent not yet within).
  static constexpr int kMaxCreepSteps = 6;
  int creep_steps_ = 0;
  std::optional<nav::ValidationVerdict> verdict_;
  bool request_open_ = false;      ///< Validating: the request is still to be sent (after facing).
  bool awaiting_verdict_ = false;  ///< A request was sent and its verdict has not arrived.
  // Released by input: the observation waiting for its frame's products, since when.
  dataflow::MessageRef<dataflow::ObservationMsg> pending_obs_;
  std::int64_t pending_since_ns_ = 0;
  std::uint64_t s_comb_seq_ = 0;      ///< Source frame of the newest S_comb window applied.
  std::uint64_t query_set_seen_ = 0;  ///< Newest query set id received (any query).
  std::uint64_t last_acted_seq_ = 0;  ///< Newest frame the mission acted on.
  std::uint64_t stale_steps_ = 0;
  std::uint64_t plan_failures_ = 0;
  std::uint32_t request_id_ = 0;
  double target_z_ = 0.5;
  bool approach_blocked_ = false;
  bool arrived_ = false;
  nav::Pose2D pose_;
  nav::Waypoint target_;

  // Stuck handling (per episode: the obstacles are physical).
  static constexpr std::size_t kMaxArtificialObstacles = 256;
  std::vector<CellIndex> artificial_obstacles_;
  std::vector<std::uint8_t> navigable_, occupied_;  ///< The planner's map with them.
  nav::Pose2D last_pose_;
  dataflow::ActionKind last_action_ = dataflow::ActionKind::kStop;
  int stuck_steps_ = 0;

  // Planning state.
  std::optional<nav::Waypoint> planned_goal_;
  bool planned_is_object_ = false;
  nav::Path path_;
  std::vector<nav::Waypoint> waypoints_;
  std::uint64_t planned_map_seq_ = 0;
  std::uint64_t map_seq_ = 0;
};

/// Registers stage type "mission" (stage_registry.hpp). Keys: map (parseMapConfig),
/// instructions ("first|second|third", required), method (divnav | onemap), query_scope
/// (all | stated | primary; divnav only), validation (divnav only), step_budget,
/// continue_after_not_found, consensus_top_percent, look_around_turns.
///
/// Released by input (wall clock), an observation waits up to max_wait_ms (stage_registry.hpp)
/// for the products of its own frame (the query in force for it, candidates, S_comb, layers,
/// detections, a pending verdict); past that the mission stops the robot for this step and
/// decides nothing (counted stale). On a timer or in lockstep it never waits.
Status registerMissionStage(StageRegistry& registry);

}  // namespace divnav::graph
