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
/// The policy is nav::MissionController (mission_controller.hpp: who decides what); this stage is
/// its plumbing: it waits for the products of a frame, converts the messages to the controller's
/// step input, holds the frame of the approached object by reference for validation, and turns
/// the step output into the instruction, validation request, path, action and status messages.
/// Rejected places are not written into the map's searched layer C (the update stage owns it):
/// the controller keeps them (nav::GoalExclusions), and the search goal is the select stage's
/// choice unless excluded, else the best remaining candidate (nav::GoalSelector::resolve()).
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
#include "divnav/nav/mission_controller.hpp"

namespace divnav::graph {

class StageRegistry;

/// kDivNav: DIV-Nav with the non-proximity relations applied as map operators and unsatisfiable
/// instructions ended with a reason (issue 17, beyond the paper). kDivNavPaper: DIV-Nav as
/// published (the relations are only validated, the search runs to the step budget).
/// kOneMap: the paper's baseline (the primary target alone, no validation).
enum class MissionMethod { kDivNav, kOneMap, kDivNavPaper };
const char* missionMethodName(MissionMethod method) noexcept;
std::optional<MissionMethod> missionMethodFromName(std::string_view name) noexcept;

struct MissionStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  std::vector<std::string> instructions;  ///< The episode's targets, in order (1..16).
  /// A robot's operator instead: the instructions come in on the `instruction` topic (another
  /// stage produces it, e.g. ros2_instructions) and `instructions` is empty. Each is one target
  /// under its own query id; a newer instruction ends the current target (it is superseded) and
  /// starts at once, since the decompose and query stages answer the newest query. Between
  /// instructions the robot stands still. DIV-Nav's full query scope only (the producer sets it).
  bool instructions_from_topic = false;
  MissionMethod method = MissionMethod::kDivNav;
  /// kDivNav ablations (kOneMap always queries kPrimary and never validates): the query scope of
  /// the instructions (kStated: without the inferred/implied targets), and validation before
  /// FOUND (false: FOUND at the approached detection, as the baseline).
  QueryScope query_scope = QueryScope::kAll;
  bool validation = true;
  /// kDivNav only (the other methods never end a search early): `enabled` (default true) ends a
  /// target whose stated constraint no explored place meets (nav::UnsatisfiableConfig).
  nav::UnsatisfiableConfig unsatisfiable = {.enabled = true};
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

/// The controller's config from the stage's (the map's grid and agent radius, the method).
nav::MissionControllerConfig missionControllerConfig(const MissionStageConfig& config);

class MissionStage final : public dataflow::Stage {
 public:
  MissionStage(std::string name, const MissionStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;

  const nav::MissionController& controller() const noexcept { return controller_; }
  const nav::MissionStateMachine& machine() const noexcept { return controller_.machine(); }
  bool finished() const noexcept { return controller_.finished(); }
  int targetIndex() const noexcept { return controller_.targetIndex(); }
  std::uint64_t queryId() const noexcept { return query_id_; }
  std::uint64_t validationsSent() const noexcept { return validations_sent_; }
  std::uint64_t rejections() const noexcept { return controller_.rejections(); }
  const std::vector<float>& combined() const noexcept { return s_comb_; }

 private:
  void drainInputs();
  /// Released by input: whether the products of `frame` (or newer) are all here.
  bool inputsReadyFor(const dataflow::MsgHeader& frame) const noexcept;
  void onObservation(const dataflow::MessageRef<dataflow::ObservationMsg>& ref);
  /// The controller started target `index`: send its instruction, forget the old query's inputs.
  void startTarget(int index);
  /// instructions_from_topic: the newest instruction that came, if any, becomes the target.
  void takeInstruction();
  /// Forgets the inputs of the previous query (a new target under query_id_ / instruction_).
  void resetQueryInputs();
  void sendInstruction(const std::string& text);
  void publishAction(nav::MissionAction action, const dataflow::MsgHeader& h);
  /// `termination`: why the target was given up (state kTerminatedNotFound), else kNone.
  void publishStatus(const dataflow::MsgHeader& h, nav::MissionState state, double distance,
                     nav::TerminationReason termination = nav::TerminationReason::kNone);
  void publishPath(const dataflow::MsgHeader& h, const nav::PlanReport& plan);
  void sendValidation(const dataflow::ObservationMsg& obs, const nav::ValidationOrder& order);
  void logEvents(const nav::MissionStepOutput& out);
  /// The evidence of a kConstraintNotSatisfied ending, in words (for the status and the log).
  std::string unsatisfiedDetail() const;

  MissionStageConfig config_;
  nav::MissionController controller_;

  dataflow::Subscription<dataflow::QuerySetMsg> query_in_;
  dataflow::Subscription<dataflow::CandidatesMsg> candidates_in_;
  dataflow::Subscription<dataflow::LayersMsg> layers_in_;
  dataflow::Subscription<dataflow::MapWindowMsg> combined_in_;
  dataflow::Subscription<dataflow::DetectionsMsg> detections_in_;
  dataflow::Subscription<dataflow::ObservationMsg> observation_in_;
  dataflow::Subscription<dataflow::ValidationResultMsg> verdict_in_;
  dataflow::Subscription<dataflow::InstructionMsg> instruction_in_;  ///< instructions_from_topic
  dataflow::Publisher<dataflow::InstructionMsg> instruction_out_;
  dataflow::Publisher<dataflow::ActionMsg> action_out_;
  dataflow::Publisher<dataflow::ValidationRequestMsg> validation_out_;
  dataflow::Publisher<dataflow::PathMsg> path_out_;
  dataflow::Publisher<dataflow::MissionStatusMsg> status_out_;

  // Per episode.
  bool started_ = false;
  std::uint64_t query_id_ = 0;  ///< Last instruction sent.
  std::uint64_t action_id_ = 0;
  std::uint64_t validations_sent_ = 0;

  // Inputs of the current query.
  bool query_ready_ = false;  ///< The query set of query_id_ arrived.
  Decomposition decomposition_;
  std::vector<std::string> query_texts_;     ///< The query set's texts, then its relation texts.
  dataflow::SatisfactionEvidence evidence_;  ///< Newest evidence of the current query.
  std::string termination_detail_;           ///< For the status of the step that ended a query.
  std::uint64_t rejections_at_start_ = 0;    ///< controller_.rejections() when the target began.
  std::string instruction_;
  bool s_comb_complete_ = false;
  std::vector<float> s_comb_;
  std::uint64_t s_comb_seq_ = 0;             ///< Source frame of the newest S_comb window applied.
  std::optional<std::uint64_t> layers_seq_;  ///< Source frame of the newest layers (any query).
  dataflow::MessageRef<dataflow::CandidatesMsg> candidates_;
  dataflow::MessageRef<dataflow::DetectionsMsg> detections_;
  std::vector<nav::FrameDetection> frame_detections_;  ///< detections_' items, for the step.
  /// The latest frame in which the approached object was detected (a low object leaves the
  /// view when the robot is close: validation then uses this frame).
  struct HeldView {
    dataflow::MessageRef<dataflow::ObservationMsg> frame;  ///< Held by reference, not copied.
    PixelBox box;
  };
  HeldView held_;
  bool awaiting_verdict_ = false;  ///< A request was sent and its verdict has not arrived.

  // Released by input: the observation waiting for its frame's products, since when.
  dataflow::MessageRef<dataflow::ObservationMsg> pending_obs_;
  std::int64_t pending_since_ns_ = 0;
  std::uint64_t query_set_seen_ = 0;  ///< Newest query set id received (any query).
  std::uint64_t last_acted_seq_ = 0;  ///< Newest frame the mission acted on.
  std::uint64_t stale_steps_ = 0;
};

/// Registers stage type "mission" (stage_registry.hpp). Keys: map (parseMapConfig),
/// instructions ("first|second|third", required unless instructions_from: topic),
/// instructions_from (config | topic), method (divnav | divnav-paper | onemap), query_scope
/// (all | stated | primary; divnav only), validation (divnav only), step_budget,
/// continue_after_not_found, consensus_top_percent, look_around_turns, end_unsatisfiable
/// (divnav only), unsatisfiable_margin, unsatisfiable_window_steps, unsatisfiable_max_growth,
/// unsatisfiable_min_steps (nav::UnsatisfiableConfig).
///
/// Released by input (wall clock), an observation waits up to max_wait_ms (stage_registry.hpp)
/// for the products of its own frame (the query in force for it, candidates, S_comb, layers,
/// detections, a pending verdict); past that the mission stops the robot for this step and
/// decides nothing (counted stale). On a timer or in lockstep it never waits.
Status registerMissionStage(StageRegistry& registry);

}  // namespace divnav::graph
