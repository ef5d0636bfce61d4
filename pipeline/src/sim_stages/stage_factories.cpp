// SIMULATION: YAML factories of the simulator, perception and language stages (sim, encode, detect,
// decompose, validate) for the stage registry. Keys are listed in docs/simulator.md and
// docs/language.md. SIMULATION: every scene-backed stage reads `scene_seed` / `scene_path`; stages
// of one process with the same scene share one copy (built once).
#include <cmath>
#include <map>
#include <mutex>

#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/detect_stage.hpp"
#include "divnav/graph/encode_stage.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/graph/validate_stage.hpp"
#include "divnav/models/model_loader.hpp"
#include "divnav/sim_stages/sim_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"

namespace divnav::graph {

namespace {

using StagePtr = Expected<std::unique_ptr<dataflow::Stage>>;

Status bad(const std::string& where, const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, where + ": " + what);
}

Status all(std::initializer_list<Status> list) {
  for (const Status& s : list) {
    if (!s) return s;
  }
  return Status::ok();
}

Status readName(ConfigFields& f, const std::string& type, std::string& name) {
  name = type;
  if (Status s = f.get("name", name); !s) return s;
  if (name.empty()) return bad(f.where(), "'name' must not be empty");
  return Status::ok();
}

Status readSeed(ConfigFields& f, const char* key, std::uint64_t& out) { return f.get(key, out); }

Status readProbability(ConfigFields& f, const char* key, double& out) {
  if (Status s = f.get(key, out); !s) return s;
  if (!(out >= 0.0 && out <= 1.0)) return bad(f.where(), std::string("'") + key + "' in [0, 1]");
  return Status::ok();
}

/// scene_seed / scene_path -> the scene, shared by the stages of this process that ask for it.
Expected<std::shared_ptr<const sim::Scene>> sharedScene(ConfigFields& f) {
  SimSceneSource src;
  if (Status s = readSeed(f, "scene_seed", src.seed); !s) return s;
  if (Status s = f.get("scene_path", src.scene_path); !s) return s;
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const sim::Scene>> cache;
  const std::string key =
      src.scene_path.empty() ? "seed:" + std::to_string(src.seed) : "file:" + src.scene_path;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto hit = cache[key].lock()) return hit;
  auto scene = loadSimScene(src);
  if (!scene) return Status(scene.status().code(), f.where() + ": " + scene.status().message());
  cache[key] = *scene;
  return *scene;
}

Status readEncoder(ConfigFields& f, sim::SimEncoderConfig& c) {
  int space_seed = static_cast<int>(c.space.seed);
  Status s = all({f.get("dim", c.space.dim), f.get("grid_rows", c.grid_rows),
                  f.get("grid_cols", c.grid_cols), f.get("patch_noise", c.patch_noise),
                  f.get("space_seed", space_seed), readSeed(f, "noise_seed", c.noise_seed)});
  if (!s) return s;
  if (space_seed < 0) return bad(f.where(), "'space_seed' must be >= 0");
  c.space.seed = static_cast<std::uint64_t>(space_seed);
  if (Status v = c.validate(); !v) return bad(f.where(), v.message());
  return Status::ok();
}

Status readLvlm(ConfigFields& f, LvlmConfig& c) {
  int timeout_ms = static_cast<int>(c.http.total_timeout_ms);
  Status s = all({f.get("lvlm_url", c.base_url), f.get("lvlm_model", c.model),
                  f.get("lvlm_api_key_env", c.api_key_env), f.get("lvlm_timeout_ms", timeout_ms),
                  f.get("lvlm_max_attempts", c.max_attempts)});
  if (!s) return s;
  if (timeout_ms <= 0) return bad(f.where(), "'lvlm_timeout_ms' must be > 0");
  if (c.max_attempts < 1) return bad(f.where(), "'lvlm_max_attempts' must be >= 1");
  c.http.total_timeout_ms = timeout_ms;
  c.http.connect_timeout_ms = std::min<long>(c.http.connect_timeout_ms, timeout_ms);
  return Status::ok();
}

// sim: scene_seed, scene_path, width_px, height_px, hfov_deg, max_depth_m,
//      depth_noise_std_per_m, dropout_probability, noise_seed, episodes_path, generate_episode,
//      episode_index, episode_seed, start_x_m, start_y_m, start_yaw_deg (all three or none),
//      actions_per_tick, latest_action_only, step_on_action, action_timeout_ms, first_query_epoch,
//      publish_ground_truth, forward_step_m, turn_step_deg
StagePtr makeSim(const YAML::Node& n) {
  ConfigFields f(n, "stage 'sim'");
  std::string name;
  if (Status s = readName(f, "sim", name); !s) return s;
  SimStageConfig c;
  auto scene = sharedScene(f);
  if (!scene) return scene.status();
  constexpr double kUnset = 1e300;  // finite, so the getter accepts it as the default
  double sx = kUnset, sy = kUnset, syaw = kUnset;
  Status s = all({f.get("width_px", c.renderer.camera.width_px),
                  f.get("height_px", c.renderer.camera.height_px),
                  f.get("hfov_deg", c.renderer.camera.hfov_deg),
                  f.get("max_depth_m", c.renderer.camera.max_depth_m),
                  f.get("depth_noise_std_per_m", c.renderer.depth_noise_std_per_m),
                  readProbability(f, "dropout_probability", c.renderer.dropout_probability),
                  readSeed(f, "noise_seed", c.renderer.noise_seed),
                  f.get("episodes_path", c.episodes_path),
                  f.get("generate_episode", c.generate_episode),
                  f.get("episode_index", c.episode_index),
                  readSeed(f, "episode_seed", c.episodes.seed),
                  f.get("start_x_m", sx),
                  f.get("start_y_m", sy),
                  f.get("start_yaw_deg", syaw),
                  f.get("actions_per_tick", c.actions_per_tick),
                  f.get("latest_action_only", c.latest_action_only),
                  f.get("step_on_action", c.step_on_action),
                  f.get("action_timeout_ms", c.action_timeout_ms),
                  readSeed(f, "first_query_epoch", c.first_query_epoch),
                  f.get("publish_ground_truth", c.publish_ground_truth),
                  f.get("forward_step_m", c.agent.forward_step_m),
                  f.get("turn_step_deg", c.agent.turn_step_deg),
                  f.finish()});
  if (!s) return s;
  const int given = (sx != kUnset) + (sy != kUnset) + (syaw != kUnset);
  if (given == 3) {
    c.start_pose = sim::AgentPose{sx, sy, syaw * M_PI / 180.0};
  } else if (given != 0) {
    return bad(f.where(), "start_x_m, start_y_m and start_yaw_deg go together");
  }
  auto stage = SimStage::create(name, c, *scene);
  if (!stage) return Status(stage.status().code(), f.where() + ": " + stage.status().message());
  return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
}

// encode: backend (sim | torchscript | model | colour; encode_stage.hpp); sim: scene_seed,
// scene_path, dim, grid_rows, grid_cols, patch_noise, space_seed, noise_seed
StagePtr makeEncode(const YAML::Node& n) {
  ConfigFields f(n, "stage 'encode'");
  std::string name, backend = "sim";
  if (Status s = all({readName(f, "encode", name), f.get("backend", backend)}); !s) return s;
  if (backend != "sim") {
    auto stage = makeImageEncodeStage(f, name, backend);
    if (!stage) return stage.status();
    return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
  }
  auto scene = sharedScene(f);
  if (!scene) return scene.status();
  sim::SimEncoderConfig enc;
  if (Status s = all({readEncoder(f, enc), f.finish()}); !s) return s;
  auto stage = makeSimEncodeStage(name, *scene, enc);
  if (!stage) return stage.status();
  return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
}

// detect: backend (sim | torchscript | opencv | model: model_card; detect_stage.hpp); sim:
// scene_seed, scene_path, expected_dim, max_depth_m, min_depth_pixels, all_query_texts,
//         max_recall, confusion_probability, false_positive_rate, seed
StagePtr makeDetect(const YAML::Node& n) {
  ConfigFields f(n, "stage 'detect'");
  std::string name, backend = "sim";
  if (Status s = all({readName(f, "detect", name), f.get("backend", backend)}); !s) return s;
  if (backend == "model" || backend == "torchscript" || backend == "opencv") {
    auto stage = makeModelDetectStage(f, name, backend);
    if (!stage) return stage.status();
    return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
  }
  if (backend != "sim") {
    return bad(f.where(), "backend '" + backend + "' is not sim, torchscript, opencv or model");
  }
  auto scene = sharedScene(f);
  if (!scene) return scene.status();
  DetectStageConfig c;
  sim::SimDetectorConfig d;
  Status s = all({f.get("expected_dim", c.expected_dim), f.get("max_depth_m", c.max_depth_m),
                  f.get("min_depth_pixels", c.min_depth_pixels),
                  f.get("all_query_texts", c.all_query_texts),
                  readProbability(f, "max_recall", d.max_recall),
                  readProbability(f, "confusion_probability", d.confusion_probability),
                  readProbability(f, "false_positive_rate", d.false_positive_rate),
                  readSeed(f, "seed", d.seed), f.finish()});
  if (!s) return s;
  if (Status v = d.validate(); !v) return bad(f.where(), v.message());
  auto stage = makeSimDetectStage(name, c, *scene, d);
  if (!stage) return stage.status();
  return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
}

// decompose: backend (rules|lvlm), synchronous, language_dir, lexicon_path, lvlm_url, lvlm_model,
//            lvlm_api_key_env, lvlm_timeout_ms, lvlm_max_attempts; text_encoder (sim | model);
//            model: text_encoder_card (a model card, models/model_loader.hpp); sim: scene_seed,
//            scene_path, dim, space_seed (the encode stage's values)
StagePtr makeDecompose(const YAML::Node& n) {
  ConfigFields f(n, "stage 'decompose'");
  std::string name, text_encoder = "sim", text_card;
  if (Status s = all({readName(f, "decompose", name), f.get("text_encoder", text_encoder),
                      f.get("text_encoder_card", text_card)});
      !s) {
    return s;
  }
  if (text_encoder != "sim" && text_encoder != "model") {
    return bad(f.where(), "text_encoder '" + text_encoder + "' is not sim or model");
  }
  if ((text_encoder == "model") != !text_card.empty()) {
    return bad(f.where(), "text_encoder model goes with 'text_encoder_card' (and only it)");
  }
  std::shared_ptr<const sim::Scene> scene;
  if (text_encoder == "sim") {
    auto shared = sharedScene(f);
    if (!shared) return shared.status();
    scene = std::move(*shared);
  }
  DecomposeStageConfig c;
  sim::SimEncoderConfig enc;
  std::string backend = "rules";
  Status s = all({f.get("backend", backend), f.get("synchronous", c.synchronous),
                  f.get("language_dir", c.language_dir), f.get("lexicon_path", c.lexicon_path),
                  readLvlm(f, c.lvlm), scene ? readEncoder(f, enc) : Status::ok(), f.finish()});
  if (!s) return s;
  if (backend == "rules") {
    c.backend = DecomposeBackend::kRules;
  } else if (backend == "lvlm") {
    c.backend = DecomposeBackend::kLvlm;
  } else {
    return bad(f.where(), "backend '" + backend + "' is not rules or lvlm");
  }
  if (!scene) {
    auto text = models::loadTextEncoder(text_card);
    if (!text) return bad(f.where(), text.status().message());
    auto stage = DecomposeStage::create(name, c, std::shared_ptr<TextEncoder>(std::move(*text)));
    if (!stage) return stage.status();
    return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
  }
  auto stage = makeSimDecomposeStage(name, c, scene, enc);
  if (!stage) return stage.status();
  return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
}

// validate: backend (sim|lvlm), synchronous, timeout_s; sim: scene_seed, scene_path,
//           false_reject_rate, false_accept_rate, seed; lvlm: lvlm_url, lvlm_model,
//           lvlm_api_key_env, lvlm_timeout_ms, lvlm_max_attempts, language_dir
StagePtr makeValidate(const YAML::Node& n) {
  ConfigFields f(n, "stage 'validate'");
  std::string name;
  if (Status s = readName(f, "validate", name); !s) return s;
  ValidateStageConfig c;
  sim::SimValidatorConfig v;
  LvlmConfig lvlm;
  std::string backend = "sim";
  std::string language_dir;
  SimSceneSource unused;
  Status s =
      all({f.get("backend", backend), f.get("synchronous", c.synchronous),
           f.get("timeout_s", c.timeout_s),
           readProbability(f, "false_reject_rate", v.false_reject_rate),
           readProbability(f, "false_accept_rate", v.false_accept_rate),
           readSeed(f, "seed", v.seed), readLvlm(f, lvlm), f.get("language_dir", language_dir)});
  if (!s) return s;
  if (c.timeout_s < 0.0) return bad(f.where(), "'timeout_s' must be >= 0");
  Expected<std::unique_ptr<ValidateStage>> stage = Status(ErrorCode::kInternal, "unset");
  if (backend == "sim") {
    auto scene = sharedScene(f);
    if (!scene) return scene.status();
    if (Status fin = f.finish(); !fin) return fin;
    stage = makeSimValidateStage(name, c, *scene, v);
  } else if (backend == "lvlm") {
    // The scene keys are accepted (and ignored) so one layout can switch backends.
    (void)readSeed(f, "scene_seed", unused.seed);
    (void)f.get("scene_path", unused.scene_path);
    if (Status fin = f.finish(); !fin) return fin;
    stage = ValidateStage::createLvlm(name, c, lvlm, language_dir);
  } else {
    return bad(f.where(), "backend '" + backend + "' is not sim or lvlm");
  }
  if (!stage) return stage.status();
  return StagePtr(std::unique_ptr<dataflow::Stage>(std::move(*stage)));
}

}  // namespace

Status registerSimStages(StageRegistry& registry) {
  return all({registry.add("sim", makeSim), registry.add("encode", makeEncode),
              registry.add("detect", makeDetect)});
}

Status registerLanguageStages(StageRegistry& registry) {
  return all({registry.add("decompose", makeDecompose), registry.add("validate", makeValidate)});
}

}  // namespace divnav::graph
