#include "divnav/graph/stage_registry.hpp"

#include <algorithm>
#include <cmath>

#include "divnav/graph/blend_stage.hpp"
#include "divnav/graph/integrate_stage.hpp"
#include "divnav/graph/mission_stage.hpp"
#include "divnav/graph/query_stage.hpp"
#include "divnav/graph/select_stage.hpp"
#include "divnav/graph/update_stage.hpp"
#include "divnav/models/model_loader.hpp"

namespace divnav::graph {

namespace {

Status bad(const std::string& where, const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, where + ": " + what);
}

}  // namespace

ConfigFields::ConfigFields(const YAML::Node& node, std::string where)
    : node_(node),
      where_(std::move(where)),
      known_{"type",         "name",          "period_ms",        "phase_ms",
             "release",      "min_period_ms", "max_input_age_ms", "max_wait_ms",
             "test_delay_ms"} {}

template <typename T>
Status ConfigFields::getAs(const char* key, T& out, const char* type_name) {
  known_.emplace_back(key);
  if (!node_ || !node_.IsMap()) return Status::ok();
  const YAML::Node v = node_[key];
  if (!v) return Status::ok();
  if (!v.IsScalar()) return bad(where_, std::string("'") + key + "' must be a " + type_name);
  try {
    out = v.as<T>();
  } catch (const YAML::Exception&) {
    return bad(where_,
               std::string("'") + key + "' must be a " + type_name + ", got '" + v.Scalar() + "'");
  }
  return Status::ok();
}

Status ConfigFields::get(const char* key, int& out) { return getAs(key, out, "integer"); }
Status ConfigFields::get(const char* key, std::uint64_t& out) {
  // yaml-cpp would wrap a negative scalar into a huge unsigned value: refuse it first.
  if (node_ && node_.IsMap() && node_[key] && node_[key].IsScalar() &&
      node_[key].Scalar().rfind('-', 0) == 0) {
    return bad(where_,
               std::string("'") + key + "' must be >= 0, got '" + node_[key].Scalar() + "'");
  }
  return getAs(key, out, "non-negative integer");
}
Status ConfigFields::get(const char* key, double& out) {
  double v = out;
  if (Status s = getAs(key, v, "number"); !s) return s;
  if (!std::isfinite(v)) return bad(where_, std::string("'") + key + "' must be finite");
  out = v;
  return Status::ok();
}
Status ConfigFields::get(const char* key, float& out) {
  double v = out;
  if (Status s = get(key, v); !s) return s;
  out = static_cast<float>(v);
  return Status::ok();
}
Status ConfigFields::get(const char* key, bool& out) { return getAs(key, out, "boolean"); }
Status ConfigFields::get(const char* key, std::string& out) { return getAs(key, out, "string"); }

Expected<YAML::Node> ConfigFields::child(const char* key) {
  known_.emplace_back(key);
  if (!node_ || !node_.IsMap()) return YAML::Node();
  const YAML::Node v = node_[key];
  if (!v || v.IsNull()) return YAML::Node();
  if (!v.IsMap()) return bad(where_, std::string("'") + key + "' must be a map");
  return v;
}

Status ConfigFields::finish() const {
  if (!node_ || node_.IsNull()) return Status::ok();
  if (!node_.IsMap()) return bad(where_, "config must be a map");
  std::string unknown;
  for (const auto& kv : node_) {
    // A list, map or null as a key (`[a]: 1`, `: 1`) cannot be a field name; as<std::string>()
    // would throw.
    if (!kv.first.IsScalar())
      return bad(where_, "every key must be a name (found a key that is not)");
    const std::string& k = kv.first.Scalar();
    if (std::find(known_.begin(), known_.end(), k) == known_.end()) {
      unknown += (unknown.empty() ? "'" : ", '") + k + "'";
    }
  }
  if (!unknown.empty()) return bad(where_, "unknown key(s) " + unknown);
  return Status::ok();
}

Expected<BeliefMapConfig> parseMapConfig(const YAML::Node& node, const std::string& where) {
  ConfigFields f(node, where + " map");
  std::string preset = "sim";
  if (Status s = f.get("preset", preset); !s) return s;
  BeliefMapConfig c;
  if (preset == "sim" || preset == "simulation") {
    c = BeliefMapConfig::simulation();
  } else if (preset == "robot") {
    c = BeliefMapConfig::realRobot();
  } else {
    return bad(f.where(), "preset '" + preset + "' is not sim or robot");
  }
  std::string storage = c.storage == FeatureStorage::kFloat16 ? "f16" : "f32";
  for (Status s : {f.get("size_x", c.grid.size_x), f.get("size_y", c.grid.size_y),
                   f.get("cell_size_m", c.grid.cell_size_m), f.get("feature_dim", c.feature_dim),
                   f.get("tile_size_cells", c.tile_size_cells), f.get("storage", storage),
                   f.get("occupied_threshold", c.occupied_threshold),
                   f.get("agent_radius_m", c.agent_radius_m)}) {
    if (!s) return s;
  }
  if (storage == "f32") {
    c.storage = FeatureStorage::kFloat32;
  } else if (storage == "f16") {
    c.storage = FeatureStorage::kFloat16;
  } else {
    return bad(f.where(), "storage '" + storage + "' is not f32 or f16");
  }
  if (c.grid.size_x <= 0 || c.grid.size_y <= 0 || c.grid.size_x > 4096 || c.grid.size_y > 4096) {
    return bad(f.where(), "size_x/size_y must be 1..4096");
  }
  if (!(c.grid.cell_size_m > 0.0)) return bad(f.where(), "cell_size_m must be > 0");
  if (c.feature_dim <= 0 || c.feature_dim > 4096)
    return bad(f.where(), "feature_dim must be 1..4096");
  if (c.tile_size_cells <= 0 || c.tile_size_cells > 64) {
    return bad(f.where(), "tile_size_cells must be 1..64");
  }
  if (Status s = f.finish(); !s) return s;
  return c;
}

Status StageRegistry::add(const std::string& type, StageFactory factory) {
  if (type.empty() || !factory) return bad("stage registry", "empty type or factory");
  if (!factories_.emplace(type, std::move(factory)).second) {
    return bad("stage registry", "stage type '" + type + "' registered twice");
  }
  return Status::ok();
}

std::vector<std::string> StageRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& kv : factories_) out.push_back(kv.first);
  return out;
}

Expected<std::unique_ptr<dataflow::Stage>> StageRegistry::create(const std::string& type,
                                                                 const YAML::Node& config) const {
  auto it = factories_.find(type);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& kv : factories_) known += (known.empty() ? "" : ", ") + kv.first;
    return bad("stage type '" + type + "'", "unknown (known: " + known + ")");
  }
  if (config && !config.IsNull() && !config.IsMap()) {
    return bad("stage '" + type + "'", "config must be a map");
  }
  ConfigFields common(config, "stage '" + type + "'");
  double period_ms = 625.0;
  double phase_ms = 0.0;
  double min_period_ms = 0.0;
  double max_input_age_ms = 0.0;
  double max_wait_ms = 0.0;
  double test_delay_ms = 0.0;
  std::string release = "timer";
  for (Status s :
       {common.get("period_ms", period_ms), common.get("phase_ms", phase_ms),
        common.get("release", release), common.get("min_period_ms", min_period_ms),
        common.get("max_input_age_ms", max_input_age_ms), common.get("max_wait_ms", max_wait_ms),
        common.get("test_delay_ms", test_delay_ms)}) {
    if (!s) return s;
  }
  runtime::SchedulerConfig sched;
  sched.period_ns = static_cast<std::int64_t>(std::llround(period_ms * 1e6));
  sched.phase_ns = static_cast<std::int64_t>(std::llround(phase_ms * 1e6));
  sched.min_period_ns = static_cast<std::int64_t>(std::llround(min_period_ms * 1e6));
  if (release == "input") {
    sched.release = runtime::Release::kInput;
  } else if (release != "timer") {
    return bad("stage '" + type + "'", "release must be timer or input, not '" + release + "'");
  }
  if (Status s = sched.validate(); !s) {
    return bad("stage '" + type + "'", "period_ms/phase_ms/min_period_ms: " + s.message());
  }
  if (!(max_input_age_ms >= 0.0) || !(max_wait_ms >= 0.0)) {
    return bad("stage '" + type + "'",
               "max_input_age_ms and max_wait_ms must be >= 0 (0: two / four periods)");
  }
  if (!(test_delay_ms >= 0.0 && test_delay_ms <= 60'000.0)) {
    return bad("stage '" + type + "'", "test_delay_ms must be in [0, 60000]");
  }
  auto stage = it->second(config);
  if (!stage) return stage.status();
  if (!*stage) return Status(ErrorCode::kInternal, "stage '" + type + "': factory returned null");
  (*stage)->setSchedule(sched);
  (*stage)->setMaxInputAgeNs(static_cast<std::int64_t>(std::llround(max_input_age_ms * 1e6)));
  (*stage)->setMaxWaitNs(static_cast<std::int64_t>(std::llround(max_wait_ms * 1e6)));
  (*stage)->setTestDelayNs(static_cast<std::int64_t>(std::llround(test_delay_ms * 1e6)));
  return stage;
}

namespace {

std::string stageName(ConfigFields& f, const std::string& type, Status& st) {
  std::string name = type;
  st = f.get("name", name);
  if (st && name.empty()) st = bad(f.where(), "'name' must not be empty");
  return name;
}

template <typename Cfg>
Status readMap(ConfigFields& f, Cfg& cfg) {
  auto node = f.child("map");
  if (!node) return node.status();
  auto map = parseMapConfig(*node, f.where());
  if (!map) return map.status();
  cfg.map = *map;
  return Status::ok();
}

using StagePtr = Expected<std::unique_ptr<dataflow::Stage>>;

StagePtr makeIntegrate(const YAML::Node& n) {
  ConfigFields f(n, "stage 'integrate'");
  Status st;
  const std::string name = stageName(f, "integrate", st);
  if (!st) return st;
  IntegrateStageConfig cfg;
  if (Status s = readMap(f, cfg); !s) return s;
  cfg.integration = cfg.map.grid.cell_size_m == BeliefMapConfig::realRobot().grid.cell_size_m
                        ? IntegrationConfig::realRobot()
                        : IntegrationConfig::simulation();
  std::string integration = "";
  if (Status s = f.get("integration", integration); !s) return s;
  if (integration == "sim") {
    cfg.integration = IntegrationConfig::simulation();
  } else if (integration == "robot") {
    cfg.integration = IntegrationConfig::realRobot();
  } else if (!integration.empty()) {
    return bad(f.where(), "integration '" + integration + "' is not sim or robot");
  }
  // The blur, over the preset's (the evaluation's blur study changes it).
  for (Status s : {f.get("blur_radius_m", cfg.integration.blur_radius_m),
                   f.get("blur_depth_factor", cfg.integration.depth_factor)}) {
    if (!s) return s;
  }
  if (!(cfg.integration.blur_radius_m >= 0.0 && cfg.integration.blur_radius_m <= 5.0) ||
      !(cfg.integration.depth_factor >= 0.0 && cfg.integration.depth_factor <= 1.0)) {
    return bad(f.where(), "blur_radius_m must be in [0, 5] and blur_depth_factor in [0, 1]");
  }
  for (Status s :
       {f.get("max_pose_jump_m", cfg.max_pose_jump_m), f.get("max_speed_mps", cfg.max_speed_mps),
        f.get("relocalise_after", cfg.relocalise_after)}) {
    if (!s) return s;
  }
  if (!(cfg.max_pose_jump_m >= 0.0) || !(cfg.max_speed_mps >= 0.0) || cfg.relocalise_after < 0) {
    return bad(f.where(), "max_pose_jump_m, max_speed_mps and relocalise_after must be >= 0");
  }
  if (Status s = f.finish(); !s) return s;
  return std::unique_ptr<dataflow::Stage>(std::make_unique<IntegrateStage>(name, cfg));
}

StagePtr makeUpdate(const YAML::Node& n) {
  ConfigFields f(n, "stage 'update'");
  Status st;
  const std::string name = stageName(f, "update", st);
  if (!st) return st;
  UpdateStageConfig cfg;
  if (Status s = readMap(f, cfg); !s) return s;
  for (Status s : {f.get("checkpoint_path", cfg.checkpoint_path),
                   f.get("checkpoint_every", cfg.checkpoint_every),
                   f.get("footprint_half_size_m", cfg.footprint_half_size_m),
                   f.get("footprint_bonus", cfg.footprint_bonus)}) {
    if (!s) return s;
  }
  if (cfg.checkpoint_every < 1) return bad(f.where(), "checkpoint_every must be >= 1");
  if (cfg.footprint_half_size_m < 0.0 || cfg.footprint_bonus < 0.0f) {
    return bad(f.where(), "footprint_half_size_m and footprint_bonus must be >= 0");
  }
  if (Status s = f.finish(); !s) return s;
  auto stage = UpdateStage::create(name, cfg);
  if (!stage) return stage.status();
  return std::unique_ptr<dataflow::Stage>(std::move(*stage));
}

StagePtr makeQuery(const YAML::Node& n) {
  ConfigFields f(n, "stage 'query'");
  Status st;
  const std::string name = stageName(f, "query", st);
  if (!st) return st;
  QueryStageConfig cfg;
  if (Status s = readMap(f, cfg); !s) return s;
  if (Status s = f.get("full_refresh_ticks", cfg.full_refresh_ticks); !s) return s;
  if (Status s = f.get("combine", cfg.combine); !s) return s;
  if (Status s = f.get("alpha", cfg.alpha); !s) return s;
  if (Status s = cfg.validate(); !s) return bad(f.where(), s.message());
  if (Status s = f.finish(); !s) return s;
  auto stage = QueryStage::create(name, cfg);
  if (!stage) return stage.status();
  return std::unique_ptr<dataflow::Stage>(std::move(*stage));
}

StagePtr makeBlend(const YAML::Node& n) {
  ConfigFields f(n, "stage 'blend'");
  Status st;
  const std::string name = stageName(f, "blend", st);
  if (!st) return st;
  BlendStageConfig cfg;
  if (Status s = f.get("alpha", cfg.alpha); !s) return s;
  if (!(cfg.alpha >= 0.0f && cfg.alpha <= 1.0f)) return bad(f.where(), "alpha must be in [0, 1]");
  if (Status s = f.finish(); !s) return s;
  return std::unique_ptr<dataflow::Stage>(std::make_unique<BlendStage>(name, cfg));
}

StagePtr makeSelect(const YAML::Node& n) {
  ConfigFields f(n, "stage 'select'");
  Status st;
  const std::string name = stageName(f, "select", st);
  if (!st) return st;
  SelectStageConfig cfg;
  if (Status s = readMap(f, cfg); !s) return s;
  if (Status s = f.finish(); !s) return s;
  return std::unique_ptr<dataflow::Stage>(std::make_unique<SelectStage>(name, cfg));
}

}  // namespace

Status registerCoreStages(StageRegistry& registry) {
  for (Status s : {registry.add("integrate", makeIntegrate), registry.add("update", makeUpdate),
                   registry.add("query", makeQuery), registry.add("blend", makeBlend),
                   registry.add("select", makeSelect)}) {
    if (!s) return s;
  }
  return Status::ok();
}

Expected<std::string> readModelCard(ConfigFields& f, const std::string& backend) {
  std::string card;
  if (Status s = f.get("model_card", card); !s) return s;
  if (card.empty()) {
    return Status(ErrorCode::kInvalidArgument,
                  f.where() + ": backend " + backend + " needs 'model_card'");
  }
  if (Status s = models::checkCardBackend(card, backend); !s) {
    return Status(s.code(), f.where() + ": " + s.message());
  }
  return card;
}

}  // namespace divnav::graph
