#pragma once
/// @file sim_stage.hpp
/// SIMULATION ONLY. The built-in simulated house as a stage (issue 4): owns a scene (generated from
/// a seed or loaded from a scene JSON), the agent and the ray-casting renderer. Each tick it
/// applies the queued motion commands of topic `action` (with collisions), renders the camera and
/// publishes an ObservationMsg on `observation` (rgb, depth, per-pixel instance labels,
/// intrinsics, T_W_C), its PoseMsg on `pose` and a GroundTruthMsg on `sim_ground_truth`.
///
/// Ground-truth rule: `sim_ground_truth` carries the true pose and the episode's answers; only the
/// evaluation may read it, never a navigation stage (docs/simulator.md).
///
/// Headers: observation source_seq = frame number (1, 2, ...), source_stamp_ns = the tick's clock
/// time (simulated time under the lockstep executor). The ground truth of a frame carries the
/// same source header. Depth: metres along the optical axis, +inf beyond the camera's range, 0 for
/// a dropout (optional seeded noise/dropouts: RendererConfig).
///
/// Actions (queued, `actions_per_tick` per tick, the rest wait): kStop does nothing;
/// kMoveForward / kTurnLeft / kTurnRight are the discrete steps of AgentConfig; kVelocity runs the
/// unicycle command for duration_s (0 < duration_s <= 1 s, speeds within the agent's maxima)
/// completely inside the tick (the simulator is faster than real time: the next observation shows
/// the pose after the command). An unknown kind or out-of-range velocity is rejected and counted,
/// the pose unchanged.
///
/// Control API (mission / evaluation in the same process): setEpisode() and resetAgent() are
/// thread safe; they are applied at the start of the next tick, before the actions of that tick
/// (queued actions still waiting are discarded by a reset). The const accessors (pose(),
/// pathLength(), ...) are for the tick thread or between LockstepExecutor steps only.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "divnav/dataflow/action_msg.hpp"
#include "divnav/dataflow/ground_truth_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/episode.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/scene_generator.hpp"

namespace divnav::graph {

/// Where a simulated scene comes from: a scene file if `scene_path` is set, else the generator.
struct SimSceneSource {
  std::uint64_t seed = 1;
  std::string scene_path;
  sim::SceneGeneratorConfig generator;
};

/// SIMULATION ONLY. Loads or generates the scene (deterministic in the source). Every stage that
/// needs the scene (sim, encode, detect, validate) builds it from the same source, or shares one.
Expected<std::shared_ptr<const sim::Scene>> loadSimScene(const SimSceneSource& source);

struct SimStageConfig {
  SimSceneSource scene;
  sim::AgentConfig agent;
  sim::RendererConfig renderer;  ///< Camera, depth noise, dropouts.
  /// Episode at start: from this episodes file (index `episode_index`), else generated from the
  /// scene with `episodes` (index `episode_index`), else none (agent at the first free spot).
  std::string episodes_path;
  bool generate_episode = true;
  sim::EpisodeConfig episodes;
  int episode_index = 0;
  /// Overrides the episode's start pose when set.
  std::optional<sim::AgentPose> start_pose;
  int actions_per_tick = 1;  ///< Queued actions applied per tick (>= 1).
  /// Wall-clock runs over DDS: only the newest action is applied, older ones are superseded (a
  /// late action would otherwise queue behind its successor, and the agent would execute
  /// commands planned from poses it has already left). Lockstep runs keep the queue.
  bool latest_action_only = false;
  /// Wall-clock runs over DDS, the way a benchmark simulator steps (Habitat's env.step): the next
  /// frame is rendered once the action answering the current one has arrived (action header =
  /// that frame), at most once per tick; an action for an older frame is discarded. If none
  /// comes within action_timeout_ms the frame is rendered anyway, the agent unmoved (counted as
  /// a late step). Implies latest_action_only. Best released by input (release: input) with
  /// min_period_ms = the frame period. Lockstep runs keep it off.
  bool step_on_action = false;
  double action_timeout_ms = 0.0;  ///< 0: max_wait_ms of the stage (stage_registry.hpp).
  /// The query in force for the first frame (header.query_epoch): 1 when a mission starts the
  /// episode with its first instruction. Later frames carry the epoch of the action applied.
  std::uint64_t first_query_epoch = 0;
  bool publish_ground_truth = true;
  Status validate() const;
};

/// SIMULATION ONLY.
class SimStage final : public dataflow::Stage {
 public:
  /// Builds the scene from config.scene.
  static Expected<std::unique_ptr<SimStage>> create(std::string name, const SimStageConfig& config);
  /// With a given scene (hand-made scenes in tests); config.scene is ignored.
  static Expected<std::unique_ptr<SimStage>> create(std::string name, const SimStageConfig& config,
                                                    std::shared_ptr<const sim::Scene> scene);

  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  /// Thread safe; applied at the next tick: the episode's targets go into the ground truth, the
  /// agent to its start pose (or to `start_pose` if given), path length to 0. kInvalidArgument if
  /// a target's instance is not in the scene or the pose is not free (nothing changes).
  Status setEpisode(const sim::Episode& episode,
                    std::optional<sim::AgentPose> start_pose = std::nullopt);
  /// Thread safe; applied at the next tick: puts the agent at `pose` (the current episode's start
  /// if empty) and zeroes the path length. kInvalidArgument if the pose is not free.
  Status resetAgent(std::optional<sim::AgentPose> pose = std::nullopt);

  const sim::Scene& scene() const noexcept { return *scene_; }
  std::shared_ptr<const sim::Scene> sharedScene() const noexcept { return scene_; }
  // --- tick thread / between lockstep steps only -----------------------------------------------
  const sim::AgentPose& pose() const noexcept { return agent_.pose(); }
  const sim::Agent& agent() const noexcept { return agent_; }
  const std::optional<sim::Episode>& episode() const noexcept { return episode_; }
  double pathLength() const noexcept { return path_length_m_; }
  std::uint64_t framesPublished() const noexcept { return frame_; }
  std::uint64_t actionsApplied() const noexcept { return actions_applied_; }
  std::uint64_t collisions() const noexcept { return collisions_; }
  std::uint64_t rejectedActions() const noexcept { return rejected_actions_; }
  /// step_on_action: frames rendered without the action answering the previous one.
  std::uint64_t lateSteps() const noexcept { return late_steps_; }

 private:
  SimStage(std::string name, const SimStageConfig& config, std::shared_ptr<const sim::Scene> scene,
           sim::Renderer renderer);
  Status initialEpisode();
  void applyPending();
  void applyAction(const dataflow::ActionMsg& action);
  void publish(const dataflow::TickContext& ctx);

  SimStageConfig config_;
  std::shared_ptr<const sim::Scene> scene_;
  sim::Agent agent_;
  sim::Renderer renderer_;
  sim::SimFrame frame_scratch_;
  std::optional<sim::Episode> episode_;
  sim::AgentPose start_;  ///< Start of the current episode; written under pending_mutex_.
  double path_length_m_ = 0.0;

  struct Pending {
    std::optional<sim::Episode> episode;
    bool reset = false;
    sim::AgentPose pose;
  };
  std::mutex pending_mutex_;
  std::optional<Pending> pending_;

  dataflow::Subscription<dataflow::ActionMsg> actions_;
  dataflow::Publisher<dataflow::ObservationMsg> observations_;
  dataflow::Publisher<dataflow::PoseMsg> poses_;
  dataflow::Publisher<dataflow::GroundTruthMsg> ground_truth_;
  std::uint64_t frame_ = 0;
  std::uint64_t actions_applied_ = 0;
  std::uint64_t collisions_ = 0;
  std::uint64_t rejected_actions_ = 0;
  std::uint64_t last_action_id_ = 0;
  std::uint64_t lost_actions_seen_ = 0;
  std::int64_t last_frame_ns_ = 0;  ///< step_on_action: when the current frame was published
  std::uint64_t query_epoch_ = 0;   ///< header.query_epoch of the next frame
  std::uint32_t search_epoch_ = 0;  ///< header.search_epoch of the next frame (of query_epoch_)
  std::uint64_t late_steps_ = 0;
};

/// The start pose used when there is no episode: the free spot closest to the centre of the
/// first non-hallway room (then any room), facing +x; kUnavailable if no room has one.
Expected<sim::AgentPose> findFreeStart(const sim::Scene& scene, const sim::AgentConfig& agent);

}  // namespace divnav::graph
