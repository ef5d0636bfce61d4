#pragma once
// `divnav demo` without --in-process: SIMULATION ONLY. Every stage of the graph in its own
// `divnav process` (started by `divnav launch` on a generated layout), fixed-rate on the wall
// clock, all topics over Cyclone DDS on loopback with a fresh discovery tag and domain id. This
// process is a monitor over DDS (mission status, ground truth, query set, S_i, S_comb,
// observation) and evaluates each target like the in-process runner (eval::runEpisode).
#include <cstdint>
#include <string>
#include <vector>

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
  /// SIMULATION of a robot and an offboard PC on this machine (root): two network namespaces
  /// joined by a veth pair; sim, encode, detect, integrate and update on host `robot`,
  /// decompose, validate, query, select and mission on host `offboard`, each half started by
  /// `divnav launch LAYOUT --host NAME` in its namespace with the Cyclone config the layout's
  /// `network:` map generates. This monitor runs on the robot's side. dds_config is not used.
  bool two_hosts = false;
  /// With two_hosts: the veth cut for this long (0: not) once this many frames were seen.
  double partition_s = 0.0;
  int partition_at_frame = 20;
  /// Record the run's DDS topics into this MCAP file (divnav record; empty: no recording).
  std::string record_path;
  std::vector<std::string> record_topics;  ///< Empty: every topic.
  /// With two_hosts: the Cyclone lease of the generated configs (0: 5 s longer than the
  /// partition, at least 2 s). Shorter than the partition, the hosts lose each other.
  int lease_ms = 0;
};

/// What a two-host run measured (DemoDdsInfo::two_hosts).
struct TwoHostInfo {
  std::string robot_ns, offboard_ns;  ///< The namespaces (deleted at the end).
  int lease_ms = 0;                   ///< Cyclone lease of the generated configs.
  bool partitioned = false;           ///< The link was cut (and restored).
  std::uint64_t cut_at_frame = 0;     ///< The newest frame the monitor had seen at the cut.
  double down_ms = 0.0;               ///< How long the link was down.
  /// From the link coming up to the first sample from the offboard host here (-1: none came).
  double link_recovered_ms = -1.0;
  /// From the link coming up to the first new frame: the robot's sim stepped on an action that
  /// the offboard mission decided on data that crossed the link (-1: none came).
  double graph_recovered_ms = -1.0;
  /// Mission status messages missing here (gaps in the offboard writer's sequence numbers).
  std::uint64_t status_gaps = 0;
};

/// One topic this monitor received: the writer's host, hop latency (bridge::HopSummary).
struct DemoHop {
  std::string topic, from_host;
  std::size_t count = 0;
  double p50_us = 0, p99_us = 0, max_us = 0, mean_bytes = 0;
};

/// What the run used (for summary.json).
struct DemoDdsInfo {
  int domain = 0;
  std::string tag;
  std::string layout_path;
  std::string log_path;  ///< The launcher's log (two_hosts: the robot's; offboard_log_path).
  std::string offboard_log_path;
  std::string end_reason;  ///< mission finished | time limit | interrupted | launcher exited
  int processes = 0;
  std::vector<DemoHop> hops;            ///< What the monitor received, per topic.
  std::uint64_t recorded_messages = 0;  ///< With record_path.
  std::uint64_t recorded_bytes = 0;
  bool two_hosts = false;
  TwoHostInfo two_host;
};

/// Runs the episode over DDS; fills `trace` (pictures) and calls `on_status` per mission status.
Expected<eval::EpisodeResult> runEpisodeOverDds(const eval::GeneratedEpisode& gen,
                                                const eval::EpisodeRunConfig& rc,
                                                const DemoDdsOptions& options,
                                                eval::EpisodeTrace* trace,
                                                const eval::StatusCallback& on_status,
                                                DemoDdsInfo* info);

}  // namespace divnav::cli
