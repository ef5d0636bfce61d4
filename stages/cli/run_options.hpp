#pragma once
// The options of a simulated episode run, one set for `divnav demo` and `divnav eval`: the
// method, the budget, the camera, the map, the DIV-Nav ablations and the blur, and, for runs over
// DDS, the frame period, the release mode, a wall-clock limit and the Cyclone configuration.
// Registered on a CLI11 command with one call, turned into an eval::EpisodeRunConfig with one
// check.
#include <CLI/CLI.hpp>
#include <string>

#include "demo_over_dds.hpp"
#include "divnav/core/status.hpp"
#include "divnav/eval/episode_runner.hpp"
#include "divnav/query/blend.hpp"

namespace divnav::cli {

struct RunOptions {
  std::string method = "divnav";
  int step_budget = 500;
  int image_px = 256;
  int grid_cells = 600;
  double cell_m = 0.1;
  int feature_dim = 768;
  // DIV-Nav ablations and the blur study.
  std::string query_scope = "all";
  bool no_validation = false;
  bool no_end_unsatisfiable = false;
  double unsatisfiable_margin = 0.2;
  double alpha = kDefaultBlendAlpha;
  double blur_scale = 1.0;
};

/// Adds --method, --step-budget, --image-px, --grid-cells, --cell-m, --feature-dim,
/// --query-scope, --no-validation, --alpha, --blur-scale to `cmd`.
void addRunOptions(CLI::App& cmd, RunOptions& options);

/// The run configuration of `options` under `protocol`; kInvalidArgument naming the option for
/// a value out of its range (nothing is clamped silently).
Expected<eval::EpisodeRunConfig> toRunConfig(const RunOptions& options, eval::Protocol protocol);

/// Adds --period-ms, --release, --time-limit-s, --dds-config of a run over DDS (every stage its
/// own process) to `cmd`; `when` prefixes their help ("Multi-process: ", "--transport dds: ").
/// The caller sets the other fields (out_dir, quiet).
void addDdsRunOptions(CLI::App& cmd, DemoDdsOptions& options, const std::string& when);

/// kInvalidArgument naming the option for a period outside (0, 60000] ms or a negative time
/// limit.
Status checkDdsOptions(const DemoDdsOptions& options);

}  // namespace divnav::cli
