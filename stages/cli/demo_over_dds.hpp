#pragma once
// `divnav demo` without --in-process: SIMULATION ONLY. Every stage of the graph in its own
// `divnav process` (started by `divnav launch` on a generated layout), fixed-rate on the wall
// clock, all topics over Cyclone DDS on loopback with a fresh discovery tag and domain id. This
// process is a monitor over DDS (mission status, ground truth, query set, S_i, S_comb,
// observation) and evaluates each target like the in-process runner (eval::runEpisode).
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/eval/episode_runner.hpp"

namespace divnav::cli {

struct DemoDdsOptions {
  std::string out_dir;       ///< scene.json, episode.json, layout.yaml, launch.log go here.
  double period_ms = 250.0;  ///< The frame period (release input) or every stage's period.
  /// "input": the sim steps on actions, the other stages are released by their inputs;
  /// "timer": every stage on a fixed grid, phases spread over the period in pipeline order.
  std::string release = "input";
  bool quiet = false;       ///< No progress lines on stdout (divnav eval --transport dds).
  double time_limit_s = 0;  ///< Wall-clock limit (0: targets x (budget + 100) periods + 60 s).
  std::string dds_config;   ///< Cyclone XML (empty: $DIVNAV_DDS_CONFIG, else the source tree's).
};

/// What the run used (for summary.json).
struct DemoDdsInfo {
  int domain = 0;
  std::string tag;
  std::string layout_path;
  std::string log_path;
  std::string end_reason;  ///< mission finished | time limit | interrupted | launcher exited
  int processes = 0;
};

/// Runs the episode over DDS; fills `trace` (pictures) and calls `on_status` per mission status.
Expected<eval::EpisodeResult> runEpisodeOverDds(const eval::GeneratedEpisode& gen,
                                                const eval::EpisodeRunConfig& rc,
                                                const DemoDdsOptions& options,
                                                eval::EpisodeTrace* trace,
                                                const eval::StatusCallback& on_status,
                                                DemoDdsInfo* info);

}  // namespace divnav::cli
