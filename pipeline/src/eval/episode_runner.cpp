#include "divnav/eval/episode_runner.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "divnav/dataflow/ground_truth_msg.hpp"
#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/eval/episode_scorer.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/detect_stage.hpp"
#include "divnav/graph/encode_stage.hpp"
#include "divnav/graph/integrate_stage.hpp"
#include "divnav/graph/query_stage.hpp"
#include "divnav/graph/select_stage.hpp"
#include "divnav/graph/update_stage.hpp"
#include "divnav/graph/validate_stage.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_random.hpp"
#include "divnav/sim_stages/sim_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"

namespace divnav::eval {

using namespace dataflow;

EpisodeResult newEpisodeResult(const sim::Scene& scene, const sim::Episode& episode,
                               graph::MissionMethod method) {
  EpisodeResult result;
  result.episode_id = episode.id;
  result.scene_seed = scene.seed;
  result.method = graph::missionMethodName(method);
  result.targets.resize(episode.targets.size());
  for (std::size_t i = 0; i < episode.targets.size(); ++i) {
    auto& r = result.targets[i];
    r.instruction = episode.targets[i].instruction;
    r.kind = kindLabel(episode.targets[i].kind);
    r.relations = episode.targets[i].relationCount();
    r.satisfiable = episode.targets[i].satisfiable;
  }
  return result;
}

const char* kindLabel(sim::InstructionKind kind) noexcept {
  switch (kind) {
    case sim::InstructionKind::kSimple:
      return "simple";
    case sim::InstructionKind::kAttribute:
      return "attribute";
    case sim::InstructionKind::kRelation:
      return "proximity";
    case sim::InstructionKind::kDemand:
      return "demand";
    case sim::InstructionKind::kNonProximity:
      return "non-proximity";
    case sim::InstructionKind::kFineGrained:
      return "fine-grained";
    case sim::InstructionKind::kTwoRelations:
      return "two-relation";
    case sim::InstructionKind::kNonProximityObject:
      return "non-proximity-object";
    case sim::InstructionKind::kUnsatisfiable:
      return "unsatisfiable";
  }
  return "unknown";
}

Expected<GeneratedEpisode> generateEpisode(std::uint64_t scene_seed, int index,
                                           sim::EpisodeConfig ec) {
  if (index < 0) return Status(ErrorCode::kInvalidArgument, "episode index must be >= 0");
  auto scene = sim::generateScene(scene_seed);
  if (!scene) return scene.status();
  ec.count = std::max(ec.count, index + 1);
  auto eps = sim::generateEpisodes(*scene, ec);
  if (!eps) return eps.status();
  if (static_cast<int>(eps->size()) <= index) {
    return Status(ErrorCode::kUnavailable,
                  "no episode " + std::to_string(index) + " for this scene");
  }
  GeneratedEpisode g;
  g.episode = (*eps)[static_cast<std::size_t>(index)];
  g.scene = std::make_shared<const sim::Scene>(std::move(*scene));
  return g;
}

namespace {

template <typename T>
Status require(const Expected<T>& e, const char* what) {
  if (e) return Status::ok();
  return Status(e.status().code(), std::string(what) + ": " + e.status().message());
}

}  // namespace

Expected<EpisodeResult> runEpisode(std::shared_ptr<const sim::Scene> scene,
                                   const sim::Episode& episode, const EpisodeRunConfig& cfg,
                                   EpisodeTrace* trace, const StatusCallback& on_status) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!scene) return Status(ErrorCode::kInvalidArgument, "episode runner: no scene");
  if (episode.targets.empty()) {
    return Status(ErrorCode::kInvalidArgument, "episode runner: episode without targets");
  }
  const int n_targets = static_cast<int>(episode.targets.size());

  // The bus first: stages hold message references into its pools, so it must outlive them.
  Bus bus;
  // --- stages -----------------------------------------------------------------------------------
  graph::SimStageConfig sc;
  sc.generate_episode = false;
  sc.renderer.camera.width_px = cfg.image_px;
  sc.renderer.camera.height_px = cfg.image_px;
  sc.renderer.noise_seed = sim::deriveSeed(cfg.noise_seed, "renderer");
  auto sim_stage = graph::SimStage::create("sim", sc, scene);
  if (Status s = require(sim_stage, "sim stage"); !s) return s;
  if (Status s = (*sim_stage)->setEpisode(episode); !s) return s;

  sim::SimEncoderConfig enc;
  enc.space.dim = cfg.map.feature_dim;
  enc.noise_seed = sim::deriveSeed(cfg.noise_seed, "encoder");
  graph::DecomposeStageConfig dc;
  dc.synchronous = true;
  auto decompose = graph::makeSimDecomposeStage("decompose", dc, scene, enc);
  if (Status s = require(decompose, "decompose stage"); !s) return s;
  graph::ValidateStageConfig vc;
  vc.synchronous = true;
  sim::SimValidatorConfig svc;
  svc.false_reject_rate = cfg.validator_false_reject;
  svc.false_accept_rate = cfg.validator_false_accept;
  svc.seed = sim::deriveSeed(cfg.noise_seed, "validator");
  auto validate = graph::makeSimValidateStage("validate", vc, scene, svc);
  if (Status s = require(validate, "validate stage"); !s) return s;
  auto encode = graph::makeSimEncodeStage("encode", scene, enc);
  if (Status s = require(encode, "encode stage"); !s) return s;
  graph::DetectStageConfig detc;
  sim::SimDetectorConfig sdc;
  sdc.seed = sim::deriveSeed(cfg.noise_seed, "detector");
  auto detect = graph::makeSimDetectStage("detect", detc, scene, sdc);
  if (Status s = require(detect, "detect stage"); !s) return s;
  graph::IntegrateStageConfig ic;
  ic.map = cfg.map;
  ic.integration = cfg.integration;
  graph::IntegrateStage integrate("integrate", ic);
  graph::UpdateStageConfig uc;
  uc.map = cfg.map;
  auto update = graph::UpdateStage::create("update", uc);
  if (Status s = require(update, "update stage"); !s) return s;
  graph::QueryStageConfig qc;
  qc.map = cfg.map;
  qc.alpha = cfg.blend_alpha;  // S_comb computed once, by the query stage (no blend stage)
  auto query = graph::QueryStage::create("query", qc);
  if (Status s = require(query, "query stage"); !s) return s;
  graph::SelectStageConfig selc;
  selc.map = cfg.map;
  graph::SelectStage select("select", selc);
  graph::MissionStageConfig mc;
  mc.map = cfg.map;
  mc.method = cfg.method;
  mc.query_scope = cfg.query_scope;
  mc.validation = cfg.validation;
  mc.unsatisfiable = cfg.unsatisfiable;
  for (const auto& t : episode.targets) mc.instructions.push_back(t.instruction);
  mc.mission.step_budget = cfg.step_budget;
  mc.mission.continue_after_not_found = cfg.protocol == Protocol::kRealWorld;
  graph::MissionStage mission("mission", mc);

  std::vector<Stage*> stages = {sim_stage->get(), decompose->get(), validate->get(), encode->get(),
                                detect->get(),    &integrate,       update->get(),   query->get(),
                                &select,          &mission};
  for (Stage* s : stages) {
    if (Status st = connectStage(*s, bus); !st) {
      return Status(st.code(), "connect " + s->name() + ": " + st.message());
    }
  }
  // The evaluation's own readers (the only reader of the ground truth).
  auto gt_in = bus.subscribe<GroundTruthMsg>(topics::kGroundTruth.name, topics::kGroundTruth.kind,
                                             Delivery::kLatest);
  auto status_in = bus.subscribe<MissionStatusMsg>(topics::kMissionStatus.name,
                                                   topics::kMissionStatus.kind, Delivery::kQueue);
  auto obs_in = bus.subscribe<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                              Delivery::kLatest);
  auto qs_in =
      bus.subscribe<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, Delivery::kLatest);
  if (!gt_in || !status_in || !obs_in || !qs_in) {
    return Status(ErrorCode::kInternal, "episode runner: evaluation subscriptions failed");
  }
  bus.freeze();
  runtime::SimulatedClock clock;
  LockstepExecutor exec(clock, 100'000'000);
  for (Stage* s : stages) exec.add(*s);
  if (Status s = exec.start(); !s) return s;

  // --- evaluation: the one scoring of both runners (episode_scorer.hpp) -------------------------
  EpisodeScorer scorer(*scene, episode, cfg, sc.agent, trace,
                       [&](int index, std::uint64_t, const TargetResult& r) {
                         if (!trace) return;
                         auto& t = trace->targets[static_cast<std::size_t>(index)];
                         t.s_comb = mission.combined();
                         t.query_texts = r.query_set;
                         const auto& engine = (*query)->engine();
                         t.s_i.clear();
                         for (int q = 0; q < engine.queryCount(); ++q) {
                           const auto& m = engine.similarity(q);
                           t.s_i.insert(t.s_i.end(), m.begin(), m.end());
                         }
                       });
  const int max_ticks =
      cfg.max_ticks > 0 ? cfg.max_ticks : n_targets * (cfg.step_budget + 200) + 50;
  int total_steps = 0;
  for (int tick = 0; tick < max_ticks && !scorer.stopped(); ++tick) {
    exec.step();
    scorer.onGroundTruth(gt_in->take());
    scorer.onObservation(obs_in->take());
    if (auto q = qs_in->take()) scorer.onQuerySet(*q);
    while (auto st = status_in->take()) {
      if (on_status) on_status(*st);
      scorer.onStatus(*st);
    }
    if (mission.finished() || scorer.allEnded()) break;
    total_steps = tick + 1;
  }
  // A target still running when the tick cap hit: not found (episode cap).
  scorer.endRunning("episode_cap", mission.machine().stepsInQuery());
  EpisodeResult result = std::move(scorer.result());
  result.total_steps = total_steps;
  exec.stop();
  if (trace) {
    trace->health.clear();
    for (Stage* s : stages) trace->health.push_back({"", s->name(), s->health().snapshot()});
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace divnav::eval
