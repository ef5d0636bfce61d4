#include "divnav/eval/episode_runner.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "divnav/dataflow/ground_truth_msg.hpp"
#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/eval/geodesic.hpp"
#include "divnav/graph/blend_stage.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/detect_stage.hpp"
#include "divnav/graph/encode_stage.hpp"
#include "divnav/graph/integrate_stage.hpp"
#include "divnav/graph/query_stage.hpp"
#include "divnav/graph/select_stage.hpp"
#include "divnav/graph/sim_stage.hpp"
#include "divnav/graph/update_stage.hpp"
#include "divnav/graph/validate_stage.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_random.hpp"
#include "divnav/sim/vocabulary.hpp"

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
  auto decompose = graph::DecomposeStage::createSim("decompose", dc, scene, enc);
  if (Status s = require(decompose, "decompose stage"); !s) return s;
  graph::ValidateStageConfig vc;
  vc.synchronous = true;
  sim::SimValidatorConfig svc;
  svc.false_reject_rate = cfg.validator_false_reject;
  svc.false_accept_rate = cfg.validator_false_accept;
  svc.seed = sim::deriveSeed(cfg.noise_seed, "validator");
  auto validate = graph::ValidateStage::createSim("validate", vc, scene, svc);
  if (Status s = require(validate, "validate stage"); !s) return s;
  auto encode = graph::EncodeStage::createSim("encode", scene, enc);
  if (Status s = require(encode, "encode stage"); !s) return s;
  graph::DetectStageConfig detc;
  sim::SimDetectorConfig sdc;
  sdc.seed = sim::deriveSeed(cfg.noise_seed, "detector");
  auto detect = graph::DetectStage::createSim("detect", detc, scene, sdc);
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
  auto query = graph::QueryStage::create("query", qc);
  if (Status s = require(query, "query stage"); !s) return s;
  graph::BlendStage blend("blend", graph::BlendStageConfig{cfg.blend_alpha});
  graph::SelectStageConfig selc;
  selc.map = cfg.map;
  graph::SelectStage select("select", selc);
  graph::MissionStageConfig mc;
  mc.map = cfg.map;
  mc.method = cfg.method;
  mc.query_scope = cfg.query_scope;
  mc.validation = cfg.validation;
  for (const auto& t : episode.targets) mc.instructions.push_back(t.instruction);
  mc.mission.step_budget = cfg.step_budget;
  mc.mission.continue_after_not_found = cfg.protocol == Protocol::kRealWorld;
  graph::MissionStage mission("mission", mc);

  std::vector<Stage*> stages = {sim_stage->get(), decompose->get(), validate->get(), encode->get(),
                                detect->get(),    &integrate,       update->get(),   query->get(),
                                &blend,           &select,          &mission};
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

  // --- evaluation state
  // ---------------------------------------------------------------------------
  GeodesicField field(*scene, sc.agent, 0.1);
  EpisodeResult result = newEpisodeResult(*scene, episode, cfg.method);
  if (trace) {
    trace->targets.assign(static_cast<std::size_t>(n_targets), {});
    for (int i = 0; i < n_targets; ++i) {
      trace->targets[static_cast<std::size_t>(i)].instruction =
          episode.targets[static_cast<std::size_t>(i)].instruction;
    }
  }
  int current = -1;  // target whose search is running
  double start_path = 0.0;
  std::uint64_t validations_at_start = 0;
  bool stop = false;
  const int max_ticks =
      cfg.max_ticks > 0 ? cfg.max_ticks : n_targets * (cfg.step_budget + 200) + 50;
  MessageRef<GroundTruthMsg> gt;
  MessageRef<ObservationMsg> obs;
  std::vector<std::string> texts;
  std::string primary;  // of the latest query set
  std::uint64_t rejections_at_start = 0;

  auto snapshotMaps = [&](int index) {
    if (!trace || index < 0) return;
    auto& t = trace->targets[static_cast<std::size_t>(index)];
    t.s_comb = mission.combined();
    t.query_texts = texts;
    const auto& engine = (*query)->engine();
    t.s_i.clear();
    for (int q = 0; q < engine.queryCount(); ++q) {
      const auto& m = engine.similarity(q);
      t.s_i.insert(t.s_i.end(), m.begin(), m.end());
    }
  };
  auto finishTarget = [&](int index, TargetOutcome outcome, const std::string& why, int steps) {
    auto& r = result.targets[static_cast<std::size_t>(index)];
    r.outcome = outcome;
    r.termination = why;
    r.steps = steps;
    r.path_length_m = gt ? gt->path_length_m - start_path : 0.0;
    r.validations = static_cast<int>(mission.validationsSent() - validations_at_start);
    r.rejections = static_cast<int>(mission.rejections() - rejections_at_start);
    r.approach_timeouts = mission.machine().approachTimeouts();
    r.checked_resets = mission.machine().checkedResets();
    r.query_set = texts;
    // Did the decomposition name the target? (the simulator's vocabulary: ground truth side)
    r.primary_ok =
        sim::detectorCategory(primary) == episode.targets[static_cast<std::size_t>(index)].category;
    snapshotMaps(index);
    if (cfg.protocol == Protocol::kMultiOn && outcome != TargetOutcome::kSuccess) stop = true;
  };

  for (int tick = 0; tick < max_ticks && !stop; ++tick) {
    exec.step();
    if (auto g = gt_in->take()) gt = std::move(g);
    if (auto o = obs_in->take()) obs = std::move(o);
    if (auto q = qs_in->take()) {
      texts = q->texts;
      primary = q->decomposition.primary;
    }
    if (trace && gt) trace->trajectory.push_back({gt->agent_x_m, gt->agent_y_m, gt->agent_yaw_rad});
    while (auto st = status_in->take()) {
      if (on_status) on_status(*st);
      const int idx = st->target_index;
      if (idx < 0 || idx >= n_targets) continue;
      if (idx != current && st->state != "complete") {
        current = idx;
        start_path = gt ? gt->path_length_m : 0.0;
        validations_at_start = mission.validationsSent();
        rejections_at_start = mission.rejections();
        auto& r = result.targets[static_cast<std::size_t>(idx)];
        const auto& target = episode.targets[static_cast<std::size_t>(idx)];
        if (gt) {
          r.shortest_m = field.shortestToInstance(gt->agent_x_m, gt->agent_y_m, target.instance_id,
                                                  cfg.success_radius_m);
        }
      }
      auto& r = result.targets[static_cast<std::size_t>(idx)];
      if (r.outcome != TargetOutcome::kNotAttempted || !r.termination.empty()) continue;
      if (st->state == "found") {
        const auto& target = episode.targets[static_cast<std::size_t>(idx)];
        const double d = gt ? GeodesicField::footprintDistance(*scene, target.instance_id,
                                                               gt->agent_x_m, gt->agent_y_m)
                            : -1.0;
        r.found_distance_m = d;
        const bool ok = d >= 0.0 && d <= cfg.success_radius_m;
        finishTarget(idx, ok ? TargetOutcome::kSuccess : TargetOutcome::kFalsePositive, "found",
                     static_cast<int>(st->step));
        if (trace) {
          auto& t = trace->targets[static_cast<std::size_t>(idx)];
          t.found = true;
          if (obs) {
            t.frame_width = obs->width_px;
            t.frame_height = obs->height_px;
            t.found_rgb = obs->rgb;
          }
          if (gt) t.found_pose = {gt->agent_x_m, gt->agent_y_m, gt->agent_yaw_rad};
        }
      } else if (st->state == "terminated_not_found") {
        finishTarget(idx, TargetOutcome::kNotFound, st->termination, static_cast<int>(st->step));
      }
    }
    if (mission.finished()) break;
    bool all_done = true;
    for (const auto& r : result.targets) all_done = all_done && !r.termination.empty();
    if (all_done) break;
    result.total_steps = tick + 1;
  }
  // A target still running when the tick cap hit: not found (episode cap).
  if (current >= 0 && result.targets[static_cast<std::size_t>(current)].termination.empty() &&
      !stop) {
    finishTarget(current, TargetOutcome::kNotFound, "episode_cap",
                 mission.machine().stepsInQuery());
  }
  exec.stop();
  if (trace) {
    trace->health.clear();
    for (Stage* s : stages) trace->health.push_back({"", s->name(), s->health().snapshot()});
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace divnav::eval
