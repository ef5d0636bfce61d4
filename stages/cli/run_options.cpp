#include "run_options.hpp"

#include <algorithm>

#include "divnav/graph/mission_stage.hpp"
#include "divnav/language/decomposition.hpp"

namespace divnav::cli {

namespace {

Status bad(const std::string& what) { return Status(ErrorCode::kInvalidArgument, what); }

}  // namespace

void addRunOptions(CLI::App& cmd, RunOptions& o) {
  cmd.add_option("--method", o.method,
                 "divnav | divnav-paper (DIV-Nav as published: relations only validated, no "
                 "unsatisfiable verdict) | onemap (the baseline: primary target only)")
      ->capture_default_str();
  cmd.add_option("--step-budget", o.step_budget, "Agent steps per target")->capture_default_str();
  cmd.add_option("--image-px", o.image_px, "Square camera image size")->capture_default_str();
  cmd.add_option("--grid-cells", o.grid_cells, "Map cells per side")->capture_default_str();
  cmd.add_option("--cell-m", o.cell_m, "Map cell size (m)")->capture_default_str();
  cmd.add_option("--feature-dim", o.feature_dim, "Embedding dimension (sim encoder + map)")
      ->capture_default_str();
  cmd.add_option("--query-scope", o.query_scope,
                 "divnav ablation: all (Q of the decomposition) | stated (without the "
                 "inferred/implied targets)")
      ->capture_default_str();
  cmd.add_flag("--no-validation", o.no_validation,
               "divnav ablation: FOUND at the approached detection, without validation");
  cmd.add_flag("--no-end-unsatisfiable", o.no_end_unsatisfiable,
               "divnav ablation: search an unsatisfiable instruction to the step budget");
  cmd.add_option("--unsatisfiable-margin", o.unsatisfiable_margin,
                 "divnav: end a target as not satisfiable when the explored map's best place "
                 "for all of it is this far below the level of its texts")
      ->capture_default_str();
  cmd.add_option("--alpha", o.alpha,
                 "divnav ablation: S_comb = alpha S_int + (1 - alpha) max (1: S_int only, 0: max "
                 "only)")
      ->capture_default_str();
  cmd.add_option("--blur-scale", o.blur_scale,
                 "Blur sigma (and kernel half-width) x this; 0: blur off")
      ->capture_default_str();
}

Expected<eval::EpisodeRunConfig> toRunConfig(const RunOptions& o, eval::Protocol protocol) {
  const auto method = graph::missionMethodFromName(o.method);
  if (!method) {
    return bad("--method must be divnav, divnav-paper or onemap, not \"" + o.method + "\"");
  }
  if (o.step_budget < 1) return bad("--step-budget must be >= 1");
  if (o.image_px < 16 || o.image_px > 2048) return bad("--image-px must be in [16, 2048]");
  if (o.grid_cells < 16 || o.grid_cells > 4096) return bad("--grid-cells must be in [16, 4096]");
  if (!(o.cell_m > 0.0 && o.cell_m <= 1.0)) return bad("--cell-m must be in (0, 1]");
  if (o.feature_dim < 1 || o.feature_dim > 4096) return bad("--feature-dim must be in [1, 4096]");
  const auto scope = queryScopeFromName(o.query_scope);
  if (!scope || *scope == QueryScope::kPrimary) {
    return bad(
        "--query-scope must be all or stated (the onemap method is the primary scope), "
        "not \"" +
        o.query_scope + "\"");
  }
  if (!(o.alpha >= 0.0 && o.alpha <= 1.0)) return bad("--alpha must be in [0, 1]");
  if (!(o.blur_scale >= 0.0 && o.blur_scale <= 20.0)) return bad("--blur-scale must be in [0, 20]");
  eval::EpisodeRunConfig rc;
  rc.method = *method;
  rc.protocol = protocol;
  rc.step_budget = o.step_budget;
  rc.image_px = o.image_px;
  rc.map.grid.size_x = o.grid_cells;
  rc.map.grid.size_y = o.grid_cells;
  rc.map.grid.cell_size_m = o.cell_m;
  rc.map.feature_dim = o.feature_dim;
  rc.query_scope = *scope;
  rc.validation = !o.no_validation;
  if (!(o.unsatisfiable_margin >= 0.0 && o.unsatisfiable_margin <= 2.0)) {
    return bad("--unsatisfiable-margin must be in [0, 2]");
  }
  rc.unsatisfiable.enabled = !o.no_end_unsatisfiable;
  rc.unsatisfiable.margin = static_cast<float>(o.unsatisfiable_margin);
  rc.blend_alpha = static_cast<float>(o.alpha);
  // The blur study: sigma = range x depth_factor x scale; the kernel's half-width grows with it
  // (capped at 1 m, 21 x 21 cells at 0.1 m); 0 turns the blur off.
  rc.integration.depth_factor *= o.blur_scale;
  rc.integration.blur_radius_m = std::min(rc.integration.blur_radius_m * o.blur_scale, 1.0);
  return rc;
}

void addDdsRunOptions(CLI::App& cmd, DemoDdsOptions& o, const std::string& when) {
  cmd.add_option("--period-ms", o.period_ms, when + "the frame period (wall clock)")
      ->capture_default_str();
  cmd.add_option("--release", o.release,
                 when +
                     "input (stages released by their inputs, the sim steps on actions) | timer "
                     "(fixed phases)")
      ->check(CLI::IsMember({"input", "timer"}))
      ->capture_default_str();
  cmd.add_option("--time-limit-s", o.time_limit_s,
                 when + "wall-clock limit per episode (0: from the step budget and period)");
  cmd.add_option("--dds-config", o.dds_config,
                 when +
                     "Cyclone XML (default: $DIVNAV_DDS_CONFIG, else the source tree's "
                     "deploy/cyclone/loopback.xml)");
}

Status checkDdsOptions(const DemoDdsOptions& dds) {
  if (!(dds.period_ms > 0.0 && dds.period_ms <= 60'000.0)) {
    return bad("--period-ms must be in (0, 60000]");
  }
  if (!(dds.time_limit_s >= 0.0)) return bad("--time-limit-s must be >= 0");
  return Status::ok();
}

}  // namespace divnav::cli
