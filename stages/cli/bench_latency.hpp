#pragma once
/// @file bench_latency.hpp
/// `divnav bench latency`: drives the real core stage graph (integrate, update, query, select)
/// with synthetic posed RGB-D frames at a fixed rate and measures, per frame, the time from the
/// frame's stamp (CLOCK_MONOTONIC when the harness publishes it) to the first S_comb window and
/// the first candidates message derived from it arriving back at the harness; per stage the
/// health counters (tick p50 / p99, overruns, dropped / lost / rejected / stale inputs); per
/// process CPU time and peak RSS; lost frames from the gaps in the source sequence numbers that
/// came back. Three deployments: in-process (StageThreads on one Bus), all-in-one (one
/// `divnav process` child, inputs and outputs over DDS), per-stage (one child per stage, every
/// topic over DDS); the children's per-hop latencies (bridge to bridge) are collected from their
/// logs. In process, the stages' tick traces (runtime/tick_trace.hpp) give the timeline of one
/// frame (FrameTimeline; bench/dataflow/gantt.py draws it). Anchors: Apex.AI performance_test
/// (stamp in the message, loss from sequence gaps, CPU and memory per run) and Cyclone's ddsperf
/// (run at each hop's payload size with --ddsperf).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/runtime/health_table.hpp"
#include "recorded_stream.hpp"
#include "synthetic_stream.hpp"

namespace divnav::cli {

/// The core stages of the graph the harnesses drive (bench latency, faults), in graph order.
inline constexpr const char* kCoreStageTypes[] = {"integrate", "update", "query", "select"};

/// kFile: the processes of a layout file (deploy/layouts/*.yaml, the `divnav launch` format).
enum class BenchLayout { kInProcess, kAllInOne, kPerStage, kFile };
const char* benchLayoutName(BenchLayout layout) noexcept;
/// "in-process", "all-in-one", "per-stage", or a layout file's path (kFile) ending in .yaml or
/// .yml (kInvalidArgument otherwise).
Expected<BenchLayout> benchLayoutFromName(const std::string& name);

struct LatencyBenchConfig {
  int frames = 40;
  double rate_hz = 1.6;  ///< Frames per second, and the stages' period (1 / rate).
  int map_size = 128;    ///< Map cells per side.
  int feature_dim = 16;
  int queries = 3;
  int width_px = 64;
  int height_px = 48;
  int patch_rows = 6;
  int patch_cols = 8;
  std::string release = "input";  ///< input (stages released by their inputs) | timer (phases)
  double lead_ms = 50.0;          ///< timer release: frames this long before integrate's tick
  bool ddsperf = false;           ///< also ddsperf ping/pong at each hop's payload size
  /// The DDS layouts over Cyclone's shared-memory (iceoryx) transport: <SharedMemory> enabled in
  /// a copy of the Cyclone config, every bridge on the QoS iceoryx accepts
  /// (BridgeOptions::shared_memory_qos). Needs a running RouDi (`iox-roudi -c
  /// deploy/iceoryx/roudi.toml`, package iceoryx); bench/dataflow/shm_latency.sh runs one.
  bool shared_memory = false;
  /// With shared_memory: only the sensor topics over iceoryx, the rest over UDP
  /// (BridgeOptions::shared_memory_sensors_only).
  bool shm_sensors_only = false;
  /// Every process of the run (and ddsperf, through GLIBC_TUNABLES) keeps freed memory and big
  /// blocks on the heap (realtime.hpp `malloc_keep`): no mmap / page faults per large sample.
  bool malloc_keep = false;
  /// The processes' bridge.durable_depth (0: the product's default, 256). Cyclone keeps that many
  /// cell-measurement chunks per writer for a restarted update process; until the history is
  /// full every write lands on fresh pages (docs/benchmarks.md).
  int durable_depth = 0;
  /// Every process writes all its topics on one send thread (bridge.send_thread_per_topic:
  /// false) instead of one thread per topic.
  bool one_send_thread = false;
  /// The first frames (cold pages, a growing map and durable history, discovery) run through
  /// the graph but are left out of the obs -> S_comb / candidates figures (Apex
  /// performance_test's --ignore). 0: every frame counts.
  int warmup_frames = 0;
  /// TEST ONLY: a stage ("integrate", "update", "query", "select") that sleeps this long before
  /// every tick (stage key test_delay_ms), so a known delay can be seen in the figures.
  std::string delay_stage;
  double delay_ms = 0.0;
  /// TEST ONLY: frames (0-based) whose patch embeddings are not sent (the observation is), so
  /// the graph cannot carry them through: each must show up as lost.
  std::vector<int> drop_frames;
  /// The Cyclone config of the DDS layouts (loopback.xml of the source tree by default).
  std::string cyclone_config;
  bool progress = true;  ///< A progress line on stderr while frames are sent.
  /// --replay FILE: these recorded frames (frame k is recorded frame k mod their number) instead
  /// of the synthetic stream; the image, patch grid and feature dimension are the recording's.
  std::string replay_path;
  std::shared_ptr<const std::vector<RecordedFrame>> recorded;

  double periodMs() const noexcept { return 1000.0 / rate_hz; }
  SyntheticStreamShape shape() const noexcept {
    return {width_px, height_px, patch_rows, patch_cols, feature_dim, queries};
  }
  Status validate() const;
};

/// The stages of a layout file's processes (name -> stage YAML flow maps), with the harness's map,
/// rate, release and test delay put in and checkpoints under `dir`.
Expected<std::vector<std::pair<std::string, std::vector<std::string>>>> benchLayoutFileProcesses(
    const LatencyBenchConfig& c, const std::string& file, const std::filesystem::path& dir);

/// Distribution of one end-to-end latency (ms) over the frames that came back.
struct LatencyStats {
  int sent = 0;      ///< Observations sent.
  int received = 0;  ///< Distinct source frames that came back.
  int lost = 0;      ///< sent - received: gaps in the source sequence numbers that came back.
  double min_ms = 0.0, p50_ms = 0.0, p90_ms = 0.0, p99_ms = 0.0, max_ms = 0.0, mean_ms = 0.0;
};
/// Nearest-rank percentiles of `latency_ns` (sorted inside); `sent` frames were expected.
LatencyStats latencyStats(std::vector<std::int64_t> latency_ns, int sent);

struct ProcessUsage {
  std::string name;
  double cpu_ms_per_frame = 0.0;
  double period_share = 0.0;  ///< cpu_ms_per_frame / period
  double peak_rss_mib = 0.0;
};

struct HopFigure {
  std::string topic;
  std::string into;  ///< The receiving process.
  int n = 0;
  double p50_us = 0.0, p99_us = 0.0, bytes = 0.0;
  double ddsperf_us = 0.0;          ///< ddsperf's one-way mean at that size (0: not run).
  double take_decode_p50_us = 0.0;  ///< The receiver's take + decode (HopSummary), median.
  /// The sender's part (SendSummary of the topic's writer), medians: waiting in its send
  /// thread's queue, and encode + dds_write. 0 when the writer's figures were not found.
  double send_queue_p50_us = 0.0;
  double send_write_p50_us = 0.0;
};

/// Where one frame's time went (in-process layout only: the stages' tick traces): for the frame
/// with the median obs -> candidates latency, each stage's tick that carried it, relative to the
/// frame's stamp, and when S_comb and the candidates arrived back.
struct FrameTimeline {
  std::uint64_t frame = 0;  ///< Source sequence number (0: no timeline).
  struct StageSpan {
    std::string stage;
    double start_ms = 0.0;
    double end_ms = 0.0;
  };
  std::vector<StageSpan> stages;
  double combined_ms = 0.0;
  double candidates_ms = 0.0;
};

struct LayoutReport {
  BenchLayout layout = BenchLayout::kInProcess;
  std::string name;            ///< The layout's name, or the file's path.
  LatencyStats to_combined;    ///< observation -> S_comb
  LatencyStats to_candidates;  ///< observation -> candidates
  std::vector<ProcessUsage> processes;
  std::vector<runtime::HealthRow> stages;
  std::vector<HopFigure> hops;
  FrameTimeline timeline;
  /// Per frame in source order (0-based, as --test-drop-frame): obs -> S_comb, ms (-1: never came
  /// back), so a tail can be traced to the frames it comes from (JSON
  /// `per_frame_obs_to_combined_ms`).
  std::vector<double> per_frame_combined_ms;
};

/// Runs one layout (`file`: the layout file of kFile). A layout file's processes run as they are
/// written, with the harness's map size, feature dim and rate put into every stage (a checkpoint
/// folder moves into the run's temporary folder). Errors: a stage that cannot be made or
/// connected, a bad layout file, DDS set-up, a child that cannot be started; a run in which
/// nothing came back is a report with received 0, not an error.
Expected<LayoutReport> runLatencyLayout(const LatencyBenchConfig& config, BenchLayout layout,
                                        const std::string& file = "");

/// ddsperf ping/pong (cyclonedds-tools) at each hop's size: fills HopFigure::ddsperf_us.
void measureDdsperf(const LatencyBenchConfig& config, std::vector<HopFigure>& hops);

/// The console table of one layout, and the JSON of a whole run.
std::string formatLayoutReport(const LatencyBenchConfig& config, const LayoutReport& report);
nlohmann::json benchReportToJson(const LatencyBenchConfig& config,
                                 const std::vector<LayoutReport>& reports);

}  // namespace divnav::cli
