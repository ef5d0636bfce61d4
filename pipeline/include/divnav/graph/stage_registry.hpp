#pragma once
/// @file stage_registry.hpp
/// Stage types by name: a YAML config in, a ready (unconnected) Stage out. The process host
/// (stages/host) creates every stage of a process through this, so a layout file is the whole
/// deployment description. DDS-free.
///
/// Config of one stage (a YAML map); keys common to every type:
///   type: integrate        # the registered type name (required by the host, ignored here)
///   name: integrate        # the stage's name (default: the type)
///   period_ms: 625         # tick period (default 625); with release: input, the idle tick
///   phase_ms: 0            # phase offset within the period (default 0; release: timer)
///   release: timer         # timer (fixed grid) | input (released by the arrival of input)
///   min_period_ms: 0       # release: input: least time between two ticks
///   max_input_age_ms: 0    # inputs older than this are counted stale (0: two periods)
///   max_wait_ms: 0         # release: input: longest wait for what an input depends on
///                          # (0: four periods)
///   test_delay_ms: 0       # TEST ONLY: sleep this long before every wall-clock tick (to check
///                          # a latency harness against a known delay; lockstep ignores it)
/// Every other key belongs to the type; an unknown key or a value of the wrong type is an error
/// that names the key (nothing is silently ignored).

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/map/map_config.hpp"

namespace divnav::graph {

/// Reads the keys of one config map, remembering which were read, so finish() can report the
/// unknown ones. Getters leave `out` unchanged when the key is absent.
class ConfigFields {
 public:
  /// `where` prefixes error messages ("stage 'update'"). The common keys (type, name, period_ms,
  /// phase_ms) count as known.
  ConfigFields(const YAML::Node& node, std::string where);

  Status get(const char* key, int& out);
  Status get(const char* key, std::uint64_t& out);  ///< A non-negative integer up to 2^64 - 1.
  Status get(const char* key, double& out);
  Status get(const char* key, float& out);
  Status get(const char* key, bool& out);
  Status get(const char* key, std::string& out);
  /// A nested map (null node if absent; error if present but not a map).
  Expected<YAML::Node> child(const char* key);
  /// Error naming every key that was not read.
  Status finish() const;
  const std::string& where() const noexcept { return where_; }

 private:
  template <typename T>
  Status getAs(const char* key, T& out, const char* type_name);
  YAML::Node node_;
  std::string where_;
  std::vector<std::string> known_;
};

/// The map part of a stage config:
///   map: {preset: sim|robot, size_x: 128, size_y: 128, cell_size_m: 0.1, feature_dim: 16,
///         tile_size_cells: 16, storage: f32|f16}
/// preset first, then the overrides. Absent node: the simulation preset.
Expected<BeliefMapConfig> parseMapConfig(const YAML::Node& node, const std::string& where);

/// The `model_card` key of a stage whose backend is a model card's (torchscript | opencv |
/// model): read, required, and the card's own backend checked against `backend`
/// (models::checkCardBackend). Errors name the stage and the key.
Expected<std::string> readModelCard(ConfigFields& f, const std::string& backend);

using StageFactory =
    std::function<Expected<std::unique_ptr<dataflow::Stage>>(const YAML::Node& config)>;

class StageRegistry {
 public:
  /// kInvalidArgument if `type` is already registered.
  Status add(const std::string& type, StageFactory factory);
  bool has(const std::string& type) const { return factories_.count(type) != 0; }
  std::vector<std::string> types() const;
  /// Creates a stage of `type` from `config` (a map, or null for all defaults) and applies its
  /// schedule (period_ms, phase_ms). Unknown type, unknown key or bad value: a clear error.
  Expected<std::unique_ptr<dataflow::Stage>> create(const std::string& type,
                                                    const YAML::Node& config) const;

 private:
  std::map<std::string, StageFactory> factories_;
};

/// integrate, update, query, blend, select. Keys:
///   integrate: map, integration (sim | robot; default: robot when the map has the robot preset's
///              cell size, else sim)
///   update:    map, checkpoint_path (a folder), checkpoint_every, footprint_half_size_m,
///              footprint_bonus
///   query:     map, full_refresh_ticks, combine (default true: the query stage publishes
///              S_comb itself; false: run a blend stage), alpha
///   blend:     alpha (only with a query stage that has combine: false)
///   select:    map
Status registerCoreStages(StageRegistry& registry);
/// The simulated stages (sim, encode, detect, decompose, validate) and registerBuiltinStages()
/// live in divnav_sim_stages (sim_stages/simulated_stages.hpp): this library has no simulator.

}  // namespace divnav::graph
