#pragma once
/// @file episode_runner.hpp
/// SIMULATION ONLY. One MultiON-style episode through the whole dataflow graph: every stage
/// (sim, decompose, validate, encode, detect, integrate, update, query, blend, select, mission)
/// co-located on one Bus and run in lockstep on a SimulatedClock (deterministic, as fast as the
/// machine allows). One lockstep tick = one agent step (the sim applies the mission's previous
/// action, renders, and the frame flows through the graph in the same tick).
///
/// The evaluation is the ONLY reader of `sim_ground_truth`: per target it records the outcome
/// when the mission reports FOUND (success if the agent is within the success radius of the
/// target's footprint, else a false positive) or gives up (TNF). Under the MultiON protocol a
/// false positive or a TNF ends the episode (the remaining targets are not attempted); under the
/// real-world protocol every target is attempted. The scene (for footprints and geodesic
/// shortest paths, SPL) is used here and nowhere in the navigation stages.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/mission_status_msg.hpp"
#include "divnav/eval/metrics.hpp"
#include "divnav/graph/mission_stage.hpp"
#include "divnav/integrators/integration_config.hpp"
#include "divnav/language/decomposition.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/query/blend.hpp"
#include "divnav/runtime/health_table.hpp"
#include "divnav/sim/episode.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::eval {

struct EpisodeRunConfig {
  graph::MissionMethod method = graph::MissionMethod::kDivNav;
  Protocol protocol = Protocol::kMultiOn;
  BeliefMapConfig map = BeliefMapConfig::simulation();
  IntegrationConfig integration = IntegrationConfig::simulation();  ///< Blur, pixel weights.
  // DIV-Nav ablations (the baseline ignores them): Q without the inferred/implied targets
  // (QueryScope::kStated), FOUND without validation, S_comb's alpha (1: S_int only, 0: max only).
  QueryScope query_scope = QueryScope::kAll;
  bool validation = true;
  float blend_alpha = kDefaultBlendAlpha;
  /// Method divnav only: end an unsatisfiable target with a reason (issue 17).
  nav::UnsatisfiableConfig unsatisfiable = {.enabled = true};
  int image_px = 256;     ///< Square camera image (the paper: 256 x 256, 79 deg).
  int step_budget = 500;  ///< Per target (MissionConfig::step_budget).
  int max_ticks = 0;      ///< Safety cap on lockstep ticks (0: targets x (budget + 200)).
  double success_radius_m = 0.5;
  std::uint64_t noise_seed = 1;  ///< Detector / validator / encoder noise streams.
  double validator_false_reject = 0.1;
  double validator_false_accept = 0.05;
};

/// What the demo draws (filled when a trace is given).
struct EpisodeTrace {
  std::vector<sim::AgentPose> trajectory;  ///< One pose per tick.
  struct Target {
    std::string instruction;
    std::vector<std::string> query_texts;  ///< Q as the mission's query set had it.
    std::vector<float> s_i;     ///< texts x cells: S_i at the end of the target's search.
    std::vector<float> s_comb;  ///< cells: S_comb at the end of the target's search.
    bool found = false;
    int frame_width = 0, frame_height = 0;
    std::vector<std::uint8_t> found_rgb;  ///< The camera frame at FOUND.
    sim::AgentPose found_pose;
  };
  std::vector<Target> targets;
  /// Every stage's health at the end (in-process: the stages' own counters; over DDS: the
  /// StageHealth topic, with the bridges' entries).
  std::vector<runtime::HealthRow> health;
};

/// Called with every mission status (progress display).
using StatusCallback = std::function<void(const dataflow::MissionStatusMsg&)>;

/// Runs one episode. kInvalidArgument for an episode without targets or an invalid config.
Expected<EpisodeResult> runEpisode(std::shared_ptr<const sim::Scene> scene,
                                   const sim::Episode& episode, const EpisodeRunConfig& config,
                                   EpisodeTrace* trace = nullptr,
                                   const StatusCallback& on_status = {});

/// Generates the scene of `scene_seed` and its episode `index` (0-based) of `config` (count is
/// raised to index + 1; the episodes of a house depend on config.seed and the scene's seed).
/// Deterministic.
struct GeneratedEpisode {
  std::shared_ptr<const sim::Scene> scene;
  sim::Episode episode;
};
Expected<GeneratedEpisode> generateEpisode(std::uint64_t scene_seed, int index = 0,
                                           sim::EpisodeConfig config = {});

/// An episode's result before it runs: ids, method and, per target, its instruction, kind label
/// and relation count, every outcome kNotAttempted. Both runners (lockstep, and the one over DDS
/// in stages/cli) start from it, so both score the same fields.
EpisodeResult newEpisodeResult(const sim::Scene& scene, const sim::Episode& episode,
                               graph::MissionMethod method);

/// The metrics' kind label of an instruction kind ("proximity" for kRelation, "two-relation" for
/// kTwoRelations).
const char* kindLabel(sim::InstructionKind kind) noexcept;

}  // namespace divnav::eval
