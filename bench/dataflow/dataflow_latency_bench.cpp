// bench_dataflow_latency: end-to-end latency of the five core stages, from an observation's stamp
// (CLOCK_MONOTONIC when this program publishes it) to the first S_comb window derived from it
// arriving back here, p50 / p99, in three deployments:
//   inproc     the stages on this process's Bus (StageThreads, no DDS);
//   all-in-one the stages in one `divnav process` child, inputs and S_comb over DDS;
//   multi      one `divnav process` child per stage, every topic over DDS.
// Frames are sent at the stage period (real time, default 625 ms). The children log their
// per-hop latencies per topic at shutdown; they are printed after each DDS run, and with
// --ddsperf ddsperf ping/pong runs at each topic's mean payload size in the same run.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/core/hash_uniform.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage_thread.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/runtime/health_table.hpp"

extern char** environ;

namespace {

using namespace divnav;
using namespace divnav::dataflow;
namespace fs = std::filesystem;

struct Config {
  int frames = 40;
  double period_ms = 625.0;
  int size = 128;  // map cells per side
  int dim = 16;
  int width = 64;
  int height = 48;
  int grid_rows = 6;
  int grid_cols = 8;
  int queries = 3;
  bool ddsperf = false;
  double lead_ms = 50.0;  // timer release: frames this long before the integrate stage's tick
  std::string release = "input";  // input: stages released by their inputs; timer: fixed phases
};

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// CPU seconds (user + system) and peak resident set (MiB) of a process (0: this one), from
/// /proc; zeros if it is gone.
struct ProcUsage {
  double cpu_s = 0.0;
  double peak_rss_mib = 0.0;
};
ProcUsage procUsage(pid_t pid) {
  const std::string base = pid == 0 ? std::string("/proc/self") : "/proc/" + std::to_string(pid);
  ProcUsage u;
  const std::string text = readFile(base + "/stat");
  const auto close = text.rfind(')');
  if (close != std::string::npos) {
    std::istringstream in(text.substr(close + 2));
    std::string field;
    std::vector<std::string> f;
    while (in >> field) f.push_back(field);
    // After the command: state is field 3, utime 14 and stime 15 (1-based, man proc).
    if (f.size() > 13) {
      const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
      u.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / tick;
    }
  }
  std::ifstream status(base + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) u.peak_rss_mib = std::stod(line.substr(6)) / 1024.0;
  }
  return u;
}

std::vector<std::string> stageYaml(const Config& c, const fs::path& /*dir*/) {
  const std::string map = "map: {preset: sim, size_x: " + std::to_string(c.size) +
                          ", size_y: " + std::to_string(c.size) +
                          ", feature_dim: " + std::to_string(c.dim) + "}";
  const std::string period = "period_ms: " + std::to_string(c.period_ms);
  auto phase = [&](double f) {
    return c.release == "input" ? std::string("release: input")
                                : "phase_ms: " + std::to_string(f * c.period_ms);
  };
  return {
      "{type: integrate, " + period + ", " + phase(0.0) + ", " + map + "}",
      "{type: update, " + period + ", " + phase(0.16) + ", " + map + "}",  // no checkpoint
      // The query stage blends S_comb itself (the product graph: no blend stage).
      "{type: query, " + period + ", " + phase(0.32) + ", full_refresh_ticks: 8, " + map + "}",
      "{type: select, " + period + ", " + phase(0.64) + ", " + map + "}",
  };
}

/// This program's end of the graph: inputs out, S_comb in (stamped by a collector thread woken
/// by each delivery).
struct Endpoint {
  Publisher<ObservationMsg> obs;
  Publisher<PoseMsg> pose;
  Publisher<PatchEmbeddingsMsg> patches;
  Publisher<QuerySetMsg> qset;
  Subscription<MapWindowMsg> combined_in;
  Subscription<CandidatesMsg> candidates_in;
  runtime::WakeSignal wake;
  std::thread collector;
  std::atomic<bool> stop{false};
  std::vector<std::int64_t> latency_ns;  // written by the collector thread
  std::vector<std::int64_t> candidates_ns;
  std::vector<std::uint8_t> seen;
  std::vector<std::uint8_t> seen_candidates;
  std::atomic<std::uint64_t> last_seq{0};
  double feed_cpu_s = 0.0;  ///< CPU the feeding thread spent making frames (not the graph's)

  void connect(Bus& bus, int frames) {
    obs = *bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                         "bench");
    pose = *bus.advertise<PoseMsg>(topics::kPose.name, topics::kPose.kind, "bench");
    patches = *bus.advertise<PatchEmbeddingsMsg>(topics::kPatchEmbeddings.name,
                                                 topics::kPatchEmbeddings.kind, "bench");
    qset = *bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "bench");
    bus.setSubscriber(&wake, nullptr);
    combined_in = *bus.subscribe<MapWindowMsg>(topics::kCombined.name, topics::kCombined.kind,
                                               Delivery::kQueue);
    candidates_in = *bus.subscribe<CandidatesMsg>(topics::kCandidates.name,
                                                  topics::kCandidates.kind, Delivery::kQueue);
    bus.setSubscriber(nullptr, nullptr);
    seen.assign(static_cast<std::size_t>(frames) + 2, 0);
    seen_candidates.assign(static_cast<std::size_t>(frames) + 2, 0);
    latency_ns.reserve(static_cast<std::size_t>(frames));
    candidates_ns.reserve(static_cast<std::size_t>(frames));
  }

  /// After bus.freeze(): a thread stamps each S_comb window on arrival.
  void startCollector() {
    collector = std::thread([this] {
      while (!stop.load(std::memory_order_acquire)) {
        const std::uint32_t seen_count = wake.current();
        while (auto m = combined_in.take()) {
          const std::uint64_t s = m->header.source_seq;
          if (s == 0 || s >= seen.size() || seen[s]) continue;
          seen[s] = 1;
          latency_ns.push_back(monotonicNowNs() - m->header.source_stamp_ns);
        }
        while (auto m = candidates_in.take()) {
          const std::uint64_t s = m->header.source_seq;
          if (s == 0 || s >= seen_candidates.size() || seen_candidates[s]) continue;
          seen_candidates[s] = 1;
          candidates_ns.push_back(monotonicNowNs() - m->header.source_stamp_ns);
          last_seq.store(s, std::memory_order_release);
        }
        (void)wake.waitChangedUntilNs(seen_count, monotonicNowNs() + 100'000'000, &stop);
      }
    });
  }
  void stopCollector() {
    stop.store(true, std::memory_order_release);
    wake.notify();
    if (collector.joinable()) collector.join();
  }

  void publishQuery(const Config& c) {
    Loan<QuerySetMsg> l = qset.loan();
    if (!l) return;
    l->query_id = 1;
    l->texts.assign(c.queries, "thing");
    l->embedding_dim = c.dim;
    l->embeddings.resize(static_cast<std::size_t>(c.queries) * c.dim);
    for (int q = 0; q < c.queries; ++q) {
      double n2 = 0;
      for (int k = 0; k < c.dim; ++k) {
        const float v = hashUniform(7000 + q * c.dim + k);
        l->embeddings[q * c.dim + k] = v;
        n2 += v * v;
      }
      for (int k = 0; k < c.dim; ++k)
        l->embeddings[q * c.dim + k] /= static_cast<float>(std::sqrt(n2));
    }
    qset.publish(std::move(l));
  }

  /// Frame k: a camera walking and turning in front of a wall 2-2.4 m away.
  void publishFrame(const Config& c, int k) {
    Loan<ObservationMsg> o = obs.loan();
    Loan<PatchEmbeddingsMsg> p = patches.loan();
    Loan<PoseMsg> q = pose.loan();
    if (!o || !p || !q) return;
    const std::uint64_t seq = static_cast<std::uint64_t>(k) + 1;
    o->header.source_seq = seq;
    o->width_px = c.width;
    o->height_px = c.height;
    o->depth_m.assign(static_cast<std::size_t>(c.width) * c.height, 2.0f + 0.2f * (k % 3));
    o->rgb.assign(static_cast<std::size_t>(c.width) * c.height * 3, 128);
    o->intrinsics = CameraIntrinsics::fromHorizontalFov(c.width, c.height, 90.0);
    const double yaw = 0.25 * k;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    // Optical axis (camera z) horizontal along the yaw direction; camera y points down.
    const Eigen::Vector3d z(std::cos(yaw), std::sin(yaw), 0.0);
    const Eigen::Vector3d y(0.0, 0.0, -1.0);
    const Eigen::Vector3d x = y.cross(z);
    T.block<3, 1>(0, 0) = x;
    T.block<3, 1>(0, 1) = y;
    T.block<3, 1>(0, 2) = z;
    T.block<3, 1>(0, 3) = Eigen::Vector3d(0.3 * k, 0.1 * k, 1.2);
    o->T_W_C = T;
    p->header = o->header;
    p->rows = c.grid_rows;
    p->cols = c.grid_cols;
    p->dim = c.dim;
    p->data.resize(static_cast<std::size_t>(c.grid_rows) * c.grid_cols * c.dim);
    for (std::size_t i = 0; i < p->data.size(); ++i) p->data[i] = hashUniform(seq * 1000003 + i);
    // The frame's stamp when it enters the graph (filling the synthetic frame is not the graph's).
    o->header.source_stamp_ns = monotonicNowNs();
    p->header.source_stamp_ns = o->header.source_stamp_ns;
    q->header = o->header;  // the camera pose of the frame (what select steers by)
    q->T_W_C = o->T_W_C;
    obs.publish(std::move(o));
    pose.publish(std::move(q));
    patches.publish(std::move(p));
  }
};

void reportOne(const char* mode, const char* what, const Config& c,
               const std::vector<std::int64_t>& lat_in) {
  std::vector<std::int64_t> lat = lat_in;
  std::sort(lat.begin(), lat.end());
  if (lat.empty()) {
    std::printf("%-10s  %-10s no message came back\n", mode, what);
    return;
  }
  auto at = [&](double q) {
    return lat[std::min(lat.size() - 1, static_cast<std::size_t>(q * lat.size()))] / 1e6;
  };
  std::printf(
      "%-10s  obs -> %-10s frames %3zu/%d  p50 %8.2f ms  p90 %8.2f ms  p99 %8.2f ms  max %8.2f ms"
      "  (period %.0f ms, release %s)\n",
      mode, what, lat.size(), c.frames, at(0.5), at(0.9), at(0.99), lat.back() / 1e6, c.period_ms,
      c.release.c_str());
}

void report(const char* mode, const Config& c, const Endpoint& e) {
  reportOne(mode, "S_comb", c, e.latency_ns);
  reportOne(mode, "candidates", c, e.candidates_ns);
}

void feed(Endpoint& e, const Config& c) {
  e.publishQuery(c);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(c.period_ms * 1e6));
  // Frames lead_ms before the integrate stage's tick (phase 0 on the absolute CLOCK_MONOTONIC
  // grid all stages share), so the latency is the graph's, not a random wait for the first tick;
  // the lead must cover the observation's DDS hop or the frame waits one more period.
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  auto next = std::chrono::steady_clock::time_point((now / period + 1) * period) -
              std::chrono::microseconds(static_cast<std::int64_t>(c.lead_ms * 1e3));
  auto thread_cpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  for (int k = 0; k < c.frames; ++k) {
    std::this_thread::sleep_until(next);
    const double t0 = thread_cpu();
    e.publishFrame(c, k);
    e.feed_cpu_s += thread_cpu() - t0;
    next += period;
  }
  // Let the last frame come out (five stages: at most ~5 periods).
  const auto deadline = std::chrono::steady_clock::now() + 8 * period;
  while (e.last_seq.load(std::memory_order_acquire) < static_cast<std::uint64_t>(c.frames) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int runInProcess(const Config& c, const fs::path& dir) {
  graph::StageRegistry reg;
  if (!graph::registerCoreStages(reg)) return 1;
  Bus bus;
  Endpoint e;
  std::vector<std::unique_ptr<Stage>> stages;
  for (const auto& y : stageYaml(c, dir)) {
    const YAML::Node n = YAML::Load(y);
    auto s = reg.create(n["type"].as<std::string>(), n);
    if (!s) {
      std::fprintf(stderr, "%s\n", s.status().toString().c_str());
      return 1;
    }
    stages.push_back(std::move(*s));
  }
  e.connect(bus, c.frames);
  for (auto& s : stages) {
    if (Status st = connectStage(*s, bus); !st) return 1;
  }
  bus.freeze();
  e.startCollector();
  runtime::SteadyClock clock;
  std::vector<std::unique_ptr<StageThread>> threads;
  for (auto& s : stages) {
    if (!s->start()) return 1;
    threads.push_back(std::make_unique<StageThread>(*s, clock));
  }
  const ProcUsage before = procUsage(0);
  feed(e, c);
  const ProcUsage after = procUsage(0);
  for (auto& t : threads) t->stopAndJoin();
  e.stopCollector();
  std::vector<runtime::HealthRow> rows;
  for (auto& s : stages) rows.push_back({"inproc", s->name(), s->health().snapshot()});
  std::printf("%s", runtime::formatHealthTable(rows).c_str());
  std::printf(
      "inproc      cpu %.1f ms per frame (the stages: this process less making the frames), "
      "peak RSS %.0f MiB\n",
      (after.cpu_s - before.cpu_s - e.feed_cpu_s) * 1e3 / c.frames, after.peak_rss_mib);
  report("inproc", c, e);
  return 0;
}

struct Run {
  std::string tag;
  int domain = 0;
  std::string cyclone;
  std::vector<std::pair<pid_t, std::string>> children;  // pid, log
};

pid_t spawnProcess(const Run& r, const fs::path& dir, const std::string& name,
                   const std::vector<std::string>& stages, std::string& log) {
  const std::string cfg = (dir / (name + ".yaml")).string();
  std::ofstream out(cfg);
  out << "name: " << name << "\ndds: {domain: " << r.domain << ", config: " << r.cyclone
      << "}\nstages:\n";
  for (const auto& s : stages) out << "  - " << s << "\n";
  out.close();
  log = (dir / (name + ".log")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::string exe = DIVNAV_CLI;
  std::vector<std::string> args = {exe, "process", "--config", cfg};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

struct Hop {
  double p50_us = 0, p99_us = 0, bytes = 0;
  int n = 0;
};

int runDds(const Config& c, const fs::path& dir, bool multi, std::map<std::string, Hop>& hops) {
  Run r;
  std::random_device rd;
  r.tag = "divnav-bench-" + std::to_string(getpid()) + "-" + std::to_string(rd());
  r.domain = 1 + static_cast<int>((getpid() + rd()) % 200);
  r.cyclone = std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml";
  setenv("DIVNAV_DDS_TAG", r.tag.c_str(), 1);
  auto d = dds::Domain::create(r.domain, readFile(r.cyclone));
  if (!d) return 1;
  auto p = dds::Participant::create(r.domain);
  if (!p) return 1;
  const auto stages = stageYaml(c, dir);
  const char* names[] = {"integrate", "update", "query", "select"};
  if (multi) {
    for (std::size_t i = 0; i < stages.size(); ++i) {
      std::string log;
      r.children.emplace_back(spawnProcess(r, dir, names[i], {stages[i]}, log), log);
    }
  } else {
    std::string log;
    r.children.emplace_back(spawnProcess(r, dir, "all-in-one", stages, log), log);
  }
  Bus bus;
  Endpoint e;
  e.connect(bus, c.frames);
  auto bridges = bridge::BridgeSet::attach(bus, *p, bridge::BridgeOptions{}, nullptr);
  if (!bridges) return 1;
  bus.freeze();
  if (!(*bridges)->start()) return 1;
  e.startCollector();
  // Discovery: every input and S_comb matched.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         !((*bridges)->find(topics::kObservation.name)->matched() > 0 &&
           (*bridges)->find(topics::kCombined.name)->matched() > 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // inner hops discover too
  std::vector<ProcUsage> child_before;
  for (auto& [pid, log] : r.children) child_before.push_back(procUsage(pid));
  feed(e, c);
  (*bridges)->stop(200);
  e.stopCollector();
  double cpu = 0.0, rss = 0.0;
  for (std::size_t i = 0; i < r.children.size(); ++i) {
    const ProcUsage u = procUsage(r.children[i].first);
    cpu += u.cpu_s - child_before[i].cpu_s;
    rss += u.peak_rss_mib;
  }
  std::printf(
      "%-10s  cpu %.1f ms per frame (the stage processes), peak RSS %.0f MiB summed over "
      "%zu processes\n",
      multi ? "multi" : "all-in-one", cpu * 1e3 / c.frames, rss, r.children.size());
  for (auto& [pid, log] : r.children) {
    kill(pid, SIGTERM);
    int st = 0;
    waitpid(pid, &st, 0);
  }
  report(multi ? "multi" : "all-in-one", c, e);
  (*bridges)->logHopSummaries("bench");
  // The children's hop lines: "[proc] hop divnav/X: n=.. p50_us=.. p99_us=.. max_us=..
  // mean_bytes=..".
  const std::regex re(
      R"(\[([\w.-]+)\] hop divnav/(\w+): n=(\d+) p50_us=([\d.]+) p99_us=([\d.]+) max_us=[\d.]+ mean_bytes=(\d+))");
  auto addHops = [&](const std::string& text) {
    for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
      const int n = std::stoi((*it)[3]);
      if (n == 0) continue;
      Hop h{std::stod((*it)[4]), std::stod((*it)[5]), std::stod((*it)[6]), n};
      hops[(*it)[2]] = h;
      std::printf("  hop %-20s into %-10s n %4d  p50 %9.1f us  p99 %9.1f us  %10.0f B/msg\n",
                  std::string((*it)[2]).c_str(), std::string((*it)[1]).c_str(), n, h.p50_us,
                  h.p99_us, h.bytes);
    }
  };
  for (auto& [pid, log] : r.children) addHops(readFile(log));
  const bridge::HopSummary own = (*bridges)->find(topics::kCombined.name)->hopSummary();
  if (own.count > 0) {
    hops["combined_map"] = Hop{own.p50_us, own.p99_us, own.mean_bytes, static_cast<int>(own.count)};
    std::printf("  hop %-20s into %-10s n %4zu  p50 %9.1f us  p99 %9.1f us  %10.0f B/msg\n",
                "combined_map", "bench", own.count, own.p50_us, own.p99_us, own.mean_bytes);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Config c;
  std::string modes = "inproc,all-in-one,multi";
  CLI::App app{"bench_dataflow_latency: end-to-end latency observation -> S_comb"};
  app.add_option("--modes", modes, "comma list of inproc, all-in-one, multi");
  app.add_option("--frames", c.frames, "frames per mode");
  app.add_option("--period-ms", c.period_ms, "stage period and frame interval");
  app.add_option("--size", c.size, "map cells per side");
  app.add_option("--dim", c.dim, "feature dimension");
  app.add_option("--width", c.width, "image width (px)");
  app.add_option("--height", c.height, "image height (px)");
  app.add_option("--patch-rows", c.grid_rows, "patch grid rows");
  app.add_option("--patch-cols", c.grid_cols, "patch grid cols");
  app.add_option("--lead-ms", c.lead_ms,
                 "release timer: publish frames this long before integrate's tick");
  app.add_option("--release", c.release,
                 "input (stages released by their inputs) | timer (fixed phases 0/16/32/48/64 %)")
      ->check(CLI::IsMember({"input", "timer"}));
  app.add_flag("--ddsperf", c.ddsperf, "run ddsperf ping/pong at each topic's payload size");
  CLI11_PARSE(app, argc, argv);
  const fs::path dir = fs::temp_directory_path() / ("divnav-bench-df-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::printf(
      "# map %dx%d dim %d, image %dx%d, patches %dx%d, %d queries, %d frames at %.0f ms, "
      "release %s (timer: lead %.0f ms, phases 0/16/32/48/64 %% of the period)\n",
      c.size, c.size, c.dim, c.width, c.height, c.grid_rows, c.grid_cols, c.queries, c.frames,
      c.period_ms, c.release.c_str(), c.lead_ms);
  std::map<std::string, Hop> hops;
  std::stringstream ms(modes);
  for (std::string m; std::getline(ms, m, ',');) {
    int rc = 0;
    if (m == "inproc")
      rc = runInProcess(c, dir);
    else if (m == "all-in-one")
      rc = runDds(c, dir, false, hops);
    else if (m == "multi")
      rc = runDds(c, dir, true, hops);
    else {
      std::fprintf(stderr, "unknown mode %s\n", m.c_str());
      return 2;
    }
    if (rc != 0) {
      std::fprintf(stderr, "mode %s failed\n", m.c_str());
      return rc;
    }
  }
  if (c.ddsperf) {
    const std::string uri =
        "file://" + std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml";
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    for (const auto& [topic, h] : hops) {
      const long bytes = std::max(16L, static_cast<long>(h.bytes) / 8 * 8);
      const std::string cmd =
          "ddsperf -i 8 -D 6 pong >/dev/null 2>&1 & sleep 0.5; ddsperf -i 8 -D 4 ping 10Hz size " +
          std::to_string(bytes) + " 2>&1 | grep -E 'mean' | tail -1; wait";
      std::printf("ddsperf %-20s %9ld B (RTT/2, us): ", topic.c_str(), bytes);
      std::fflush(stdout);
      if (std::system(cmd.c_str()) != 0) std::printf("(ddsperf failed)\n");
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
