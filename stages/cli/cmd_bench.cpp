// `divnav bench latency`: the latency harness of bench_latency.hpp on the command line.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "bench_latency.hpp"
#include "command_registry.hpp"
#include "divnav/host/realtime.hpp"
#include "divnav/io/timeline_chart.hpp"

namespace {

using divnav::cli::BenchLayout;

struct BenchOptions {
  divnav::cli::LatencyBenchConfig config;
  std::string layouts = "in-process,all-in-one,per-stage";
  double duration_s = 0.0;
  std::string image = "64x48";
  std::string patch_grid = "6x8";
  std::string json_path;
  std::string delay;  // STAGE:MS
  std::vector<int> drop_frames;
  std::string gantt_path;  ///< the in-process layout's frame timeline as a PNG Gantt chart
};

bool parseSize(const std::string& text, int& a, int& b) {
  const auto x = text.find('x');
  if (x == std::string::npos) return false;
  try {
    std::size_t used = 0;
    a = std::stoi(text.substr(0, x), &used);
    if (used != x) return false;
    b = std::stoi(text.substr(x + 1), &used);
    return used == text.size() - x - 1;
  } catch (const std::exception&) {
    return false;
  }
}

int runBench(BenchOptions& o) {
  auto& c = o.config;
  if (!parseSize(o.image, c.width_px, c.height_px)) {
    spdlog::error("bench latency: --image must be WxH, not '{}'", o.image);
    return 2;
  }
  if (!parseSize(o.patch_grid, c.patch_rows, c.patch_cols)) {
    spdlog::error("bench latency: --patch-grid must be ROWSxCOLS, not '{}'", o.patch_grid);
    return 2;
  }
  if (o.duration_s > 0.0) c.frames = std::max(1, static_cast<int>(o.duration_s * c.rate_hz));
  if (!o.delay.empty()) {
    const auto colon = o.delay.find(':');
    c.delay_stage = o.delay.substr(0, colon);
    try {
      c.delay_ms = colon == std::string::npos ? -1.0 : std::stod(o.delay.substr(colon + 1));
    } catch (const std::exception&) {
      c.delay_ms = -1.0;
    }
  }
  c.drop_frames = o.drop_frames;
  if (c.cyclone_config.empty()) c.cyclone_config = DIVNAV_DEFAULT_DDS_CONFIG;
  if (!c.replay_path.empty()) {
    std::ifstream xml_in(c.cyclone_config);
    std::stringstream xml;
    xml << xml_in.rdbuf();
    auto frames = divnav::cli::loadRecordedFrames(c.replay_path, xml.str(), std::max(1, c.frames));
    if (!frames) {
      spdlog::error("bench latency: --replay: {}", frames.status().toString());
      return 2;
    }
    const auto& f0 = frames->front();
    c.width_px = f0.observation.width_px;
    c.height_px = f0.observation.height_px;
    c.patch_rows = f0.patches.rows;
    c.patch_cols = f0.patches.cols;
    c.feature_dim = f0.patches.dim;
    std::printf("# replay: %zu recorded frames from %s (image %dx%d, patches %dx%d, dim %d)\n",
                frames->size(), c.replay_path.c_str(), c.width_px, c.height_px, c.patch_rows,
                c.patch_cols, c.feature_dim);
    c.recorded =
        std::make_shared<const std::vector<divnav::cli::RecordedFrame>>(std::move(*frames));
  }
  if (c.malloc_keep) {
    divnav::host::RealtimeOptions rt;
    rt.malloc_keep = true;
    for (const auto& line : divnav::host::applyRealtime(rt).lines)
      std::printf("# %s\n", line.c_str());
  }
  c.progress = c.progress && isatty(STDERR_FILENO) != 0;  // a progress line on a terminal only
  if (divnav::Status s = c.validate(); !s) {
    spdlog::error("bench latency: {}", s.message());
    return 2;
  }
  std::vector<std::pair<BenchLayout, std::string>> layouts;
  std::stringstream ls(o.layouts);
  for (std::string name; std::getline(ls, name, ',');) {
    auto l = divnav::cli::benchLayoutFromName(name);
    if (!l) {
      spdlog::error("bench latency: {}", l.status().message());
      return 2;
    }
    layouts.emplace_back(*l, name);
  }
  std::printf(
      "# bench latency: map %dx%d, dim %d, image %dx%d, patches %dx%d, %d queries, %d frames at "
      "%.2f Hz (period %.0f ms), release %s%s%s%s%s\n",
      c.map_size, c.map_size, c.feature_dim, c.width_px, c.height_px, c.patch_rows, c.patch_cols,
      c.queries, c.frames, c.rate_hz, c.periodMs(), c.release.c_str(),
      c.shared_memory ? (c.shm_sensors_only ? ", shared memory (sensor topics)" : ", shared memory")
                      : "",
      c.malloc_keep ? ", malloc_keep" : "",
      c.one_send_thread ? ", one send thread per process" : "",
      c.warmup_frames > 0
          ? (", figures after " + std::to_string(c.warmup_frames) + " warm-up frames").c_str()
          : "");
  std::fflush(stdout);
  std::vector<divnav::cli::LayoutReport> reports;
  for (const auto& [l, name] : layouts) {
    std::fprintf(stderr, "layout %s\n", name.c_str());
    auto r = divnav::cli::runLatencyLayout(c, l, name);
    if (!r) {
      spdlog::error("bench latency: layout {}: {}", name, r.status().toString());
      return 1;
    }
    if (c.ddsperf) divnav::cli::measureDdsperf(c, r->hops);
    if (!o.gantt_path.empty() && r->timeline.frame > 0) {
      std::vector<divnav::io::TimelineSpan> spans;
      for (const auto& sp : r->timeline.stages) spans.push_back({sp.stage, sp.start_ms, sp.end_ms});
      const std::vector<divnav::io::TimelineMark> marks = {
          {"S_comb back", r->timeline.combined_ms}, {"candidates back", r->timeline.candidates_ms}};
      char title[160];
      std::snprintf(title, sizeof title,
                    "%s: frame %llu (median obs -> candidates), map %d, dim %d, image %dx%d",
                    name.c_str(), static_cast<unsigned long long>(r->timeline.frame), c.map_size,
                    c.feature_dim, c.width_px, c.height_px);
      if (divnav::Status s = divnav::io::writeTimelineChart(o.gantt_path, title, spans, marks);
          !s) {
        spdlog::error("bench latency: --gantt: {}", s.toString());
        return 1;
      }
      std::printf("# wrote the Gantt chart of frame %llu to %s\n",
                  static_cast<unsigned long long>(r->timeline.frame), o.gantt_path.c_str());
    }
    std::printf("%s", divnav::cli::formatLayoutReport(c, *r).c_str());
    std::fflush(stdout);
    reports.push_back(std::move(*r));
  }
  if (!o.json_path.empty()) {
    std::ofstream out(o.json_path);
    out << divnav::cli::benchReportToJson(c, reports).dump(2) << "\n";
    if (!out) {
      spdlog::error("bench latency: cannot write {}", o.json_path);
      return 1;
    }
  }
  return 0;
}

void setupBench(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  auto* bench = app.add_subcommand("bench", "Benchmarks of the product (latency)");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand(
      "latency",
      "End-to-end and per-stage latency of the core stage graph (integrate, update, query, "
      "select) on synthetic frames, in process and over DDS, with CPU, memory and hops");
  auto& c = opt->config;
  cmd->add_option("--layout", opt->layouts,
                  "comma list of in-process, all-in-one (one divnav process), per-stage (one "
                  "process per stage), or layout files (deploy/layouts/*.yaml)")
      ->capture_default_str();
  cmd->add_option("--frames", c.frames, "frames per layout")->capture_default_str();
  cmd->add_option("--duration", opt->duration_s, "seconds per layout (instead of --frames)");
  cmd->add_option("--rate", c.rate_hz, "frames per second, and the stages' rate")
      ->capture_default_str();
  cmd->add_option("--map-size", c.map_size, "map cells per side")->capture_default_str();
  cmd->add_option("--feature-dim", c.feature_dim, "feature dimension")->capture_default_str();
  cmd->add_option("--queries", c.queries, "texts in the query set")->capture_default_str();
  cmd->add_option("--image", opt->image, "RGB-D image WxH")->capture_default_str();
  cmd->add_option("--patch-grid", opt->patch_grid, "patch grid ROWSxCOLS")->capture_default_str();
  cmd->add_option("--release", c.release, "input (stages released by their inputs) | timer")
      ->capture_default_str();
  cmd->add_option("--dds-config", c.cyclone_config, "Cyclone XML (default: loopback.xml)");
  cmd->add_option("--replay", c.replay_path,
                  "frames from an MCAP recording (divnav record, demo --record) instead of the "
                  "synthetic stream; image, patch grid and feature dimension are the recording's");
  cmd->add_flag("--ddsperf", c.ddsperf, "also run ddsperf at each hop's payload size");
  cmd->add_flag("--shm", c.shared_memory,
                "DDS layouts over Cyclone's iceoryx shared memory (needs a running iox-roudi -c "
                "deploy/iceoryx/roudi.toml; the bridges use the QoS iceoryx accepts: no "
                "deadline, keep-last 16)");
  cmd->add_flag("--shm-sensors-only", c.shm_sensors_only,
                "with --shm: only the sensor topics (observation, patches, pose) over iceoryx, "
                "every other topic over UDP with its own QoS");
  cmd->add_option("--durable-depth", c.durable_depth,
                  "cell-measurement chunks each writer keeps for a restarted reader "
                  "(bridge.durable_depth; default 256)");
  cmd->add_option("--warmup", c.warmup_frames,
                  "the first N of the frames run but are left out of the end-to-end figures "
                  "(default 0: every frame counts)");
  cmd->add_flag("--one-send-thread", c.one_send_thread,
                "each process writes all its topics on one send thread (bridge."
                "send_thread_per_topic: false; default one thread per topic)");
  cmd->add_flag("--malloc-keep", c.malloc_keep,
                "every process keeps big blocks and freed memory on the heap (rt.malloc_keep; "
                "ddsperf through GLIBC_TUNABLES)");
  cmd->add_flag("!--no-progress", c.progress, "no progress line on stderr");
  cmd->add_option("--json", opt->json_path, "write the report as JSON");
  cmd->add_option("--gantt", opt->gantt_path,
                  "write where the median frame's time went as a PNG Gantt chart (the "
                  "in-process layout's stage ticks)");
  cmd->add_option("--test-delay", opt->delay,
                  "TEST ONLY: STAGE:MS, the stage sleeps MS before every tick");
  cmd->add_option("--test-drop-frame", opt->drop_frames,
                  "TEST ONLY: a frame (0-based) whose patch embeddings are not sent");
  cmd->callback([opt] { divnav::cli::setExitCode(runBench(*opt)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupBench);
