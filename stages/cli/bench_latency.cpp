#include "bench_latency.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage_thread.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/health_monitor.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/host/realtime.hpp"
#include "health_json.hpp"
#include "proc_stats.hpp"
#include "run_tool.hpp"
#include "synthetic_stream.hpp"
#include "text_file.hpp"

extern char** environ;

namespace divnav::cli {

using namespace dataflow;
namespace fs = std::filesystem;

namespace {

/// The core stages' configs (YAML flow maps), in graph order.
std::vector<std::string> stageYaml(const LatencyBenchConfig& c) {
  const std::string map = "map: {preset: sim, size_x: " + std::to_string(c.map_size) +
                          ", size_y: " + std::to_string(c.map_size) +
                          ", feature_dim: " + std::to_string(c.feature_dim) + "}";
  const std::string period = "period_ms: " + std::to_string(c.periodMs());
  const double phases[] = {0.0, 0.16, 0.32, 0.64};  // the pre-issue-11 grid (blend was 0.48)
  std::vector<std::string> out;
  for (int i = 0; i < 4; ++i) {
    std::string s = std::string("{type: ") + kCoreStageTypes[i] + ", " + period + ", ";
    s += c.release == "input" ? std::string("release: input")
                              : "phase_ms: " + std::to_string(phases[i] * c.periodMs());
    if (c.delay_ms > 0.0 && c.delay_stage == kCoreStageTypes[i]) {
      s += ", test_delay_ms: " + std::to_string(c.delay_ms);
    }
    if (std::string(kCoreStageTypes[i]) == "query") s += ", full_refresh_ticks: 8";
    out.push_back(s + ", " + map + "}");
  }
  return out;
}

/// The harness's end of the graph: inputs out; S_comb and candidates in, stamped by a collector
/// thread woken by each delivery.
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
  std::vector<std::int64_t> combined_at_ns,
      candidates_at_ns;  ///< Per source seq: first arrival (0: none); the collector writes them
  std::vector<std::int64_t> stamp_ns;  ///< Per source seq: the frame's stamp (the feeder's)
  std::vector<std::uint8_t> seen_combined, seen_candidates;
  std::atomic<std::uint64_t> last_seq{0};
  std::atomic<int> combined_back{0};  ///< Frames with an S_comb back (for the progress line)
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
    seen_combined.assign(static_cast<std::size_t>(frames) + 2, 0);
    seen_candidates.assign(static_cast<std::size_t>(frames) + 2, 0);
    combined_at_ns.assign(static_cast<std::size_t>(frames) + 2, 0);
    candidates_at_ns.assign(static_cast<std::size_t>(frames) + 2, 0);
    stamp_ns.assign(static_cast<std::size_t>(frames) + 2, 0);
  }

  static bool note(std::uint64_t seq, std::vector<std::uint8_t>& seen,
                   std::vector<std::int64_t>& at) {
    if (seq == 0 || seq >= seen.size() || seen[seq]) return false;  // the first of each frame
    seen[seq] = 1;
    at[seq] = monotonicNowNs();
    return true;
  }

  /// After bus.freeze().
  void startCollector() {
    collector = std::thread([this] {
      while (!stop.load(std::memory_order_acquire)) {
        const std::uint32_t seen_count = wake.current();
        while (auto m = combined_in.take()) {
          if (note(m->header.source_seq, seen_combined, combined_at_ns)) {
            combined_back.fetch_add(1, std::memory_order_relaxed);
          }
        }
        while (auto m = candidates_in.take()) {
          note(m->header.source_seq, seen_candidates, candidates_at_ns);
          last_seq.store(m->header.source_seq, std::memory_order_release);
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

  void publishQuery(const LatencyBenchConfig& c) {
    Loan<QuerySetMsg> l = qset.loan();
    if (!l) return;
    fillSyntheticQuerySet(c.shape(), *l);
    qset.publish(std::move(l));
  }

  /// Frame k of the synthetic stream, stamped as it enters the graph.
  void publishFrame(const LatencyBenchConfig& c, int k, bool drop_patches) {
    Loan<ObservationMsg> o = obs.loan();
    Loan<PatchEmbeddingsMsg> p = patches.loan();
    Loan<PoseMsg> q = pose.loan();
    if (!o || !p || !q) return;
    if (c.recorded) {
      // A recorded frame, renumbered as frame k + 1 (the harness follows frames by number).
      const RecordedFrame& f = (*c.recorded)[static_cast<std::size_t>(k) % c.recorded->size()];
      *o = f.observation;
      *p = f.patches;
      *q = f.pose;
      MsgHeader h;
      h.source_seq = static_cast<std::uint64_t>(k) + 1;
      o->header = p->header = q->header = h;
    } else {
      fillSyntheticFrame(c.shape(), k, *o, *p, *q);
    }
    const std::uint64_t seq = o->header.source_seq;
    // The frame's stamp when it enters the graph (making the synthetic frame is not the graph's).
    o->header.source_stamp_ns = monotonicNowNs();
    stamp_ns[seq] = o->header.source_stamp_ns;
    p->header.source_stamp_ns = o->header.source_stamp_ns;
    q->header.source_stamp_ns = o->header.source_stamp_ns;
    obs.publish(std::move(o));
    pose.publish(std::move(q));
    if (!drop_patches) patches.publish(std::move(p));
  }
};

bool dropped(const LatencyBenchConfig& c, int k) {
  return std::find(c.drop_frames.begin(), c.drop_frames.end(), k) != c.drop_frames.end();
}

/// Sends the query set and the frames at the rate, then waits for the last frame to come out.
void feed(Endpoint& e, const LatencyBenchConfig& c) {
  e.publishQuery(c);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(c.periodMs() * 1e6));
  // Timer release: frames lead_ms before the integrate stage's tick (phase 0 on the absolute
  // CLOCK_MONOTONIC grid all stages share), so the latency is the graph's, not a random wait.
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  auto next = std::chrono::steady_clock::time_point((now / period + 1) * period) -
              std::chrono::microseconds(static_cast<std::int64_t>(c.lead_ms * 1e3));
  for (int k = 0; k < c.frames; ++k) {
    std::this_thread::sleep_until(next);
    const double t0 = threadCpuS();
    e.publishFrame(c, k, dropped(c, k));
    e.feed_cpu_s += threadCpuS() - t0;
    next += period;
    if (c.progress) {
      std::fprintf(stderr, "\r  frame %d/%d sent, %d S_comb back", k + 1, c.frames,
                   e.combined_back.load(std::memory_order_relaxed));
      std::fflush(stderr);
    }
  }
  if (c.progress) std::fprintf(stderr, "\n");
  // The last frame's way out: at most a few periods (wait up to 8).
  const auto deadline = std::chrono::steady_clock::now() + 8 * period;
  std::uint64_t last = static_cast<std::uint64_t>(c.frames);
  while (last > 0 && dropped(c, static_cast<int>(last) - 1)) --last;
  while (e.last_seq.load(std::memory_order_acquire) < last &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // stragglers of the last frame
}

/// The timeline of the frame whose candidates came back with the median latency.
FrameTimeline frameTimeline(const Endpoint& e, const std::vector<std::unique_ptr<Stage>>& stages) {
  std::vector<std::pair<std::int64_t, std::uint64_t>> by_latency;
  for (std::uint64_t seq = 1; seq < e.candidates_at_ns.size(); ++seq) {
    if (e.candidates_at_ns[seq] > 0 && e.combined_at_ns[seq] > 0 && e.stamp_ns[seq] > 0) {
      by_latency.emplace_back(e.candidates_at_ns[seq] - e.stamp_ns[seq], seq);
    }
  }
  FrameTimeline t;
  if (by_latency.empty()) return t;
  std::sort(by_latency.begin(), by_latency.end());
  t.frame = by_latency[by_latency.size() / 2].second;
  const std::int64_t stamp = e.stamp_ns[t.frame];
  auto ms = [&](std::int64_t ns) { return static_cast<double>(ns - stamp) / 1e6; };
  for (const auto& s : stages) {
    const runtime::TickTrace* trace = s->tickTrace();
    const runtime::TickTrace::Entry* entry = trace ? trace->find(t.frame) : nullptr;
    if (entry != nullptr) t.stages.push_back({s->name(), ms(entry->start_ns), ms(entry->end_ns)});
  }
  t.combined_ms = ms(e.combined_at_ns[t.frame]);
  t.candidates_ms = ms(e.candidates_at_ns[t.frame]);
  return t;
}

void finishLatencies(const LatencyBenchConfig& c, Endpoint& e, LayoutReport& r) {
  // Every observation sent counts: a frame the graph did not carry through (a test drop
  // included: the harness does not excuse its own faults) is a gap in what came back.
  // The warm-up frames run through the graph like the others and are left out of the figures
  // (their series stays in per_frame_combined_ms).
  auto measured = [&](const std::vector<std::int64_t>& at) {
    std::vector<std::int64_t> lat;
    lat.reserve(static_cast<std::size_t>(c.frames));
    for (std::size_t seq = static_cast<std::size_t>(c.warmup_frames) + 1;
         seq <= static_cast<std::size_t>(c.frames); ++seq) {
      if (at[seq] > 0) lat.push_back(at[seq] - e.stamp_ns[seq]);
    }
    return lat;
  };
  r.to_combined = latencyStats(measured(e.combined_at_ns), c.frames - c.warmup_frames);
  r.to_candidates = latencyStats(measured(e.candidates_at_ns), c.frames - c.warmup_frames);
  r.per_frame_combined_ms.assign(static_cast<std::size_t>(c.frames), -1.0);
  for (std::size_t seq = 1; seq <= r.per_frame_combined_ms.size(); ++seq) {
    if (e.combined_at_ns[seq] > 0) {
      r.per_frame_combined_ms[seq - 1] =
          static_cast<double>(e.combined_at_ns[seq] - e.stamp_ns[seq]) / 1e6;
    }
  }
}

Expected<LayoutReport> runInProcess(const LatencyBenchConfig& c) {
  graph::StageRegistry reg;
  if (Status s = graph::registerCoreStages(reg); !s) return s;
  Bus bus;
  Endpoint e;
  std::vector<std::unique_ptr<Stage>> stages;
  for (const auto& y : stageYaml(c)) {
    const YAML::Node n = YAML::Load(y);
    auto s = reg.create(n["type"].as<std::string>(), n);
    if (!s) return s.status();
    stages.push_back(std::move(*s));
  }
  e.connect(bus, c.frames);
  for (auto& s : stages) {
    if (Status st = connectStage(*s, bus); !st) return st;
  }
  bus.freeze();
  e.startCollector();
  runtime::SteadyClock clock;
  std::vector<std::unique_ptr<StageThread>> threads;
  for (auto& s : stages) s->enableTickTrace();
  for (auto& s : stages) {
    if (Status st = s->start(); !st) {
      for (auto& t : threads) t->stopAndJoin();
      e.stopCollector();
      return st;
    }
    threads.push_back(std::make_unique<StageThread>(*s, clock));
  }
  const ProcSample before = procSample(0);
  feed(e, c);
  const ProcSample after = procSample(0);
  for (auto& t : threads) t->stopAndJoin();
  e.stopCollector();
  LayoutReport r;
  r.layout = BenchLayout::kInProcess;
  r.name = benchLayoutName(r.layout);
  for (auto& s : stages) r.stages.push_back({"in-process", s->name(), s->health().snapshot()});
  const double cpu_ms = (after.cpu_s - before.cpu_s - e.feed_cpu_s) * 1e3 / c.frames;
  r.processes.push_back(
      {"in-process (less making the frames)", cpu_ms, cpu_ms / c.periodMs(), after.peak_rss_mib});
  finishLatencies(c, e, r);
  r.timeline = frameTimeline(e, stages);
  return r;
}

struct Child {
  std::string name;
  pid_t pid = -1;
  std::string log;
};

/// The bridge options of every process of a DDS layout, the harness's own included.
bridge::BridgeOptions benchBridgeOptions(const LatencyBenchConfig& c) {
  bridge::BridgeOptions o;
  o.shared_memory_qos = c.shared_memory;
  o.shared_memory_sensors_only = c.shm_sensors_only;
  o.send_thread_per_topic = !c.one_send_thread;
  if (c.durable_depth > 0) o.durable_depth = c.durable_depth;
  return o;
}

Expected<Child> spawnProcess(const fs::path& dir, int domain, const std::string& cyclone,
                             const std::string& name, const std::vector<std::string>& stages,
                             const LatencyBenchConfig& c) {
  Child child;
  child.name = name;
  const std::string cfg = (dir / (name + ".yaml")).string();
  {
    std::ofstream out(cfg);
    out << "name: " << name << "\ndds: {domain: " << domain << ", config: " << cyclone << "}\n";
    const bridge::BridgeOptions b = benchBridgeOptions(c);
    out << std::boolalpha << "bridge: {shared_memory_qos: " << b.shared_memory_qos
        << ", shared_memory_sensors_only: " << b.shared_memory_sensors_only
        << ", send_thread_per_topic: " << b.send_thread_per_topic
        << ", durable_depth: " << b.durable_depth << "}\n";
    if (c.malloc_keep) out << "rt: {malloc_keep: true}\n";
    out << "stages:\n";
    for (const auto& s : stages) out << "  - " << s << "\n";
  }
  child.log = (dir / (name + ".log")).string();
  auto pid = spawnTool({host::thisExecutable(), "process", "--config", cfg}, child.log);
  if (!pid) return Status(ErrorCode::kIo, "process for " + name + ": " + pid.status().message());
  child.pid = *pid;
  return child;
}

/// Whether an iceoryx RouDi takes clients on this host (its unix socket /tmp/roudi answers).
/// Cyclone's participant creation with shared memory on and no RouDi blocks for a minute and then
/// aborts (dds-notes.md sec. 5), so the bench checks first.
///
/// The bench does not start RouDi itself: RouDi terminates every process still registered with
/// it when it stops, and a process's iceoryx runtime stays registered until the process exits,
/// so a RouDi stopped by the harness would kill the harness. RouDi is the host's daemon, started
/// before the run (bench/dataflow/shm_latency.sh does, with deploy/iceoryx/roudi.toml).
bool roudiRunning() {
  const int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, "/tmp/roudi", sizeof addr.sun_path - 1);
  const bool ok = connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  close(fd);
  return ok;
}

/// The Cyclone config with the shared-memory transport enabled (before </Domain>).
Expected<std::string> sharedMemoryConfig(const fs::path& dir, const std::string& cyclone) {
  std::string xml = readTextFile(cyclone);
  const auto end = xml.rfind("</Domain>");
  if (end == std::string::npos) {
    return Status(ErrorCode::kInvalidArgument, "'" + cyclone + "' has no <Domain> to extend");
  }
  xml.insert(end,
             "  <SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel></SharedMemory>\n  ");
  const std::string path = (dir / "cyclone-shm.xml").string();
  std::ofstream out(path);
  out << xml;
  if (!out) return Status(ErrorCode::kIo, "cannot write " + path);
  return path;
}

void stopChildren(std::vector<Child>& children) {
  for (auto& ch : children) {
    if (ch.pid > 0) kill(ch.pid, SIGTERM);
  }
  for (auto& ch : children) {
    int st = 0;
    if (ch.pid > 0) waitpid(ch.pid, &st, 0);
    ch.pid = -1;
  }
}

/// One "[proc] <what> divnav/X: key=value ..." line of a child's log (bridge.cpp
/// logHopSummaries): the process, the topic and the raw fields. (A hand parser: std::regex trips
/// gcc 12's maybe-uninitialized warning under the sanitizers.)
struct TopicLogLine {
  std::string process;
  std::string topic;
  std::map<std::string, std::string> fields;
  /// The field `key` as a number into `out`; false if it is missing or not a number.
  bool number(const std::string& key, double& out) const {
    const auto it = fields.find(key);
    if (it == fields.end()) return false;
    try {
      out = std::stod(it->second);
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }
};

/// The lines of `text` of kind `what` ("hop", "sent").
std::vector<TopicLogLine> topicLogLines(const std::string& text, const std::string& what) {
  std::vector<TopicLogLine> out;
  const std::string mark = "] " + what + " divnav/";
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find(mark);
    if (at == std::string::npos) continue;
    const auto open = line.rfind('[', at);
    const auto colon = line.find(':', at + mark.size());
    if (open == std::string::npos || colon == std::string::npos) continue;
    TopicLogLine l;
    l.process = line.substr(open + 1, at - open - 1);
    l.topic = line.substr(at + mark.size(), colon - at - mark.size());
    std::istringstream fields(line.substr(colon + 1));
    for (std::string f; fields >> f;) {
      const auto eq = f.find('=');
      if (eq != std::string::npos) l.fields[f.substr(0, eq)] = f.substr(eq + 1);
    }
    out.push_back(std::move(l));
  }
  return out;
}

/// The children's send lines: "[proc] sent divnav/X: n=.. ... queue_p50_us=.. write_p50_us=..".
void collectSends(const std::string& text, std::map<std::string, bridge::SendSummary>& sends) {
  for (const TopicLogLine& l : topicLogLines(text, "sent")) {
    bridge::SendSummary ss;
    if (l.number("queue_p50_us", ss.queue_p50_us) && l.number("write_p50_us", ss.write_p50_us)) {
      sends[l.topic] = ss;
    }
  }
}

/// The children's hop lines: "[proc] hop divnav/X: n=.. p50_us=.. p99_us=.. max_us=..
/// mean_bytes=.. take_decode_p50_us=..", the last optional (older logs).
void collectHops(const std::string& text, std::vector<HopFigure>& hops) {
  for (const TopicLogLine& l : topicLogLines(text, "hop")) {
    HopFigure h;
    h.into = l.process;
    h.topic = l.topic;
    double n = 0.0;
    if (!(l.number("n", n) && l.number("p50_us", h.p50_us) && l.number("p99_us", h.p99_us) &&
          l.number("mean_bytes", h.bytes))) {
      continue;
    }
    h.n = static_cast<int>(n);
    if (l.fields.count("take_decode_p50_us") &&
        !l.number("take_decode_p50_us", h.take_decode_p50_us)) {
      continue;
    }
    if (h.n > 0) hops.push_back(h);
  }
}

}  // namespace

Expected<std::vector<std::pair<std::string, std::vector<std::string>>>> benchLayoutFileProcesses(
    const LatencyBenchConfig& c, const std::string& file, const std::filesystem::path& dir) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const std::exception& e) {
    return Status(ErrorCode::kParse, "layout " + file + ": " + e.what());
  }
  if (!root["processes"] || !root["processes"].IsSequence() || root["processes"].size() == 0) {
    return Status(ErrorCode::kParse, "layout " + file + ": no 'processes' list");
  }
  YAML::Node map;
  map["preset"] = "sim";
  map["size_x"] = c.map_size;
  map["size_y"] = c.map_size;
  map["feature_dim"] = c.feature_dim;
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& p : root["processes"]) {
    if (!p["name"] || !p["stages"] || !p["stages"].IsSequence()) {
      return Status(ErrorCode::kParse, "layout " + file + ": a process needs name and stages");
    }
    std::vector<std::string> stages;
    for (const auto& st : p["stages"]) {
      if (!st.IsMap() || !st["type"]) {
        return Status(ErrorCode::kParse, "layout " + file + ": a stage needs a type");
      }
      YAML::Node s = YAML::Clone(st);
      const std::string type = s["type"].as<std::string>();
      if (s["map"]) s["map"] = YAML::Clone(map);
      const double file_period = s["period_ms"] ? s["period_ms"].as<double>() : 625.0;
      s["period_ms"] = c.periodMs();
      if (c.release == "input") {
        s.remove("phase_ms");
        s["release"] = "input";
      } else if (s["phase_ms"]) {
        s["phase_ms"] = s["phase_ms"].as<double>() * c.periodMs() / file_period;
      }
      if (s["checkpoint_path"]) {
        s["checkpoint_path"] =
            (dir / (p["name"].as<std::string>() + "-" + type + ".ckpt.d")).string();
      }
      if (c.delay_ms > 0.0 && c.delay_stage == type) s["test_delay_ms"] = c.delay_ms;
      YAML::Emitter e;
      e.SetMapFormat(YAML::Flow);
      e.SetSeqFormat(YAML::Flow);
      e << s;
      stages.push_back(e.c_str());
    }
    out.emplace_back(p["name"].as<std::string>(), std::move(stages));
  }
  return out;
}

namespace {

Expected<LayoutReport> runDds(const LatencyBenchConfig& c, BenchLayout layout,
                              const std::string& file) {
  std::random_device rd;
  const std::string tag = "divnav-bench-" + std::to_string(getpid()) + "-" + std::to_string(rd());
  const int domain = 1 + static_cast<int>((static_cast<unsigned>(getpid()) + rd()) % 200);
  setenv("DIVNAV_DDS_TAG", tag.c_str(), 1);
  const fs::path dir = fs::temp_directory_path() / tag;
  fs::create_directories(dir);
  std::string cyclone = c.cyclone_config;
  if (c.shared_memory) {
    // deploy/iceoryx/roudi.toml's largest chunk: a bigger sample would abort its writer.
    constexpr std::size_t kLargestChunk = 8u << 20;
    const std::size_t layers = static_cast<std::size_t>(c.map_size) * c.map_size * 5;
    const std::size_t patches =
        static_cast<std::size_t>(c.patch_rows) * c.patch_cols * c.feature_dim * 4;
    const std::size_t image = static_cast<std::size_t>(c.width_px) * c.height_px * 9;
    if (std::max({layers, patches, image}) + 65536 > kLargestChunk) {
      return Status(ErrorCode::kInvalidArgument,
                    "--shm: a sample of this run exceeds the 8 MiB chunks of "
                    "deploy/iceoryx/roudi.toml");
    }
    if (!roudiRunning()) {
      return Status(ErrorCode::kUnavailable,
                    "--shm needs a running iceoryx RouDi (Debian package iceoryx): "
                    "iox-roudi -c deploy/iceoryx/roudi.toml & (bench/dataflow/shm_latency.sh "
                    "starts and stops one)");
    }
    auto xml = sharedMemoryConfig(dir, c.cyclone_config);
    if (!xml) return xml.status();
    cyclone = *xml;
  }
  auto dom = dds::Domain::create(domain, readTextFile(cyclone));
  if (!dom) return dom.status();
  auto participant = dds::Participant::create(domain);
  if (!participant) return participant.status();
  const auto stages = stageYaml(c);
  std::vector<Child> children;
  auto start = [&](const std::string& name, const std::vector<std::string>& list) -> Status {
    auto ch = spawnProcess(dir, domain, cyclone, name, list, c);
    if (!ch) return ch.status();
    children.push_back(*ch);
    return Status::ok();
  };
  Status started = Status::ok();
  if (layout == BenchLayout::kFile) {
    auto processes = benchLayoutFileProcesses(c, file, dir);
    if (!processes) return processes.status();
    for (const auto& [name, list] : *processes) {
      if (started) started = start(name, list);
    }
  } else if (layout == BenchLayout::kPerStage) {
    for (std::size_t i = 0; i < stages.size() && started; ++i) {
      started = start(kCoreStageTypes[i], {stages[i]});
    }
  } else {
    started = start("all-in-one", stages);
  }
  auto fail = [&](Status s) -> Expected<LayoutReport> {
    stopChildren(children);
    return s;
  };
  if (!started) return fail(started);
  Bus bus;
  Endpoint e;
  e.connect(bus, c.frames);
  auto bridges = bridge::BridgeSet::attach(bus, *participant, benchBridgeOptions(c), nullptr);
  if (!bridges) return fail(bridges.status());
  auto health = dds::HealthMonitor::create(*participant);
  if (!health) return fail(health.status());
  bus.freeze();
  if (Status s = (*bridges)->start(); !s) return fail(s);
  e.startCollector();
  // Discovery: every input and S_comb matched, then a second for the inner hops.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         !((*bridges)->find(topics::kObservation.name)->matched() > 0 &&
           (*bridges)->find(topics::kCombined.name)->matched() > 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::vector<ProcSample> before;
  for (auto& ch : children) before.push_back(procSample(ch.pid));
  feed(e, c);
  LayoutReport r;
  r.layout = layout;
  r.name = layout == BenchLayout::kFile ? file : benchLayoutName(layout);
  if (c.shared_memory) r.name += c.shm_sensors_only ? " (shm sensors)" : " (shm)";
  for (std::size_t i = 0; i < children.size(); ++i) {
    const ProcSample u = procSample(children[i].pid);
    const double cpu_ms = (u.cpu_s - before[i].cpu_s) * 1e3 / c.frames;
    r.processes.push_back({children[i].name, cpu_ms, cpu_ms / c.periodMs(), u.peak_rss_mib});
  }
  stopChildren(children);  // they publish their final health and log their hops as they stop
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  health->poll();
  for (const auto& row : health->rows()) {
    if (row.stage.find(".bridge") == std::string::npos) r.stages.push_back(row);
  }
  (*bridges)->stop(200);
  e.stopCollector();
  std::map<std::string, bridge::SendSummary> sends;
  for (auto& ch : children) {
    const std::string log = readTextFile(ch.log);
    collectHops(log, r.hops);
    collectSends(log, sends);
  }
  const bridge::HopSummary own = (*bridges)->find(topics::kCombined.name)->hopSummary();
  if (own.count > 0) {
    r.hops.push_back({topics::kCombined.name, "bench", static_cast<int>(own.count), own.p50_us,
                      own.p99_us, own.mean_bytes, 0.0, own.take_decode_p50_us});
  }
  for (const auto& b : (*bridges)->bridges()) {
    if (b->isWriter()) sends[b->topic()] = b->sendSummary();
  }
  for (HopFigure& h : r.hops) {
    if (auto it = sends.find(h.topic); it != sends.end()) {
      h.send_queue_p50_us = it->second.queue_p50_us;
      h.send_write_p50_us = it->second.write_p50_us;
    }
  }
  finishLatencies(c, e, r);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return r;
}

nlohmann::json statsJson(const LatencyStats& s) {
  return {{"sent", s.sent},     {"received", s.received}, {"lost", s.lost},
          {"min_ms", s.min_ms}, {"p50_ms", s.p50_ms},     {"p90_ms", s.p90_ms},
          {"p99_ms", s.p99_ms}, {"max_ms", s.max_ms},     {"mean_ms", s.mean_ms}};
}

}  // namespace

const char* benchLayoutName(BenchLayout layout) noexcept {
  switch (layout) {
    case BenchLayout::kInProcess:
      return "in-process";
    case BenchLayout::kAllInOne:
      return "all-in-one";
    case BenchLayout::kPerStage:
      return "per-stage";
    case BenchLayout::kFile:
      return "file";
  }
  return "?";
}

Expected<BenchLayout> benchLayoutFromName(const std::string& name) {
  for (BenchLayout l : {BenchLayout::kInProcess, BenchLayout::kAllInOne, BenchLayout::kPerStage}) {
    if (name == benchLayoutName(l)) return l;
  }
  const auto ends = [&](const std::string& ext) {
    return name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0;
  };
  if (ends(".yaml") || ends(".yml")) return BenchLayout::kFile;
  return Status(ErrorCode::kInvalidArgument,
                "layout '" + name + "': in-process, all-in-one, per-stage or a layout .yaml file");
}

Status LatencyBenchConfig::validate() const {
  auto bad = [](const std::string& what) { return Status(ErrorCode::kInvalidArgument, what); };
  if (frames < 1) return bad("frames must be >= 1");
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) return bad("rate must be in (0, 1000] Hz");
  if (map_size < 16 || map_size > 4096) return bad("map size must be in [16, 4096] cells");
  if (feature_dim < 1 || feature_dim > 4096) return bad("feature dim must be in [1, 4096]");
  if (queries < 1 || queries > 64) return bad("queries must be in [1, 64]");
  if (width_px < 8 || height_px < 8 || width_px > 8192 || height_px > 8192) {
    return bad("image size must be in [8, 8192] px a side");
  }
  if (patch_rows < 1 || patch_cols < 1 || patch_rows > height_px || patch_cols > width_px) {
    return bad("patch grid must be at least 1 x 1 and at most the image");
  }
  if (release != "input" && release != "timer") return bad("release must be input or timer");
  if (!(delay_ms >= 0.0)) return bad("the test delay must be >= 0");
  if (durable_depth < 0 || durable_depth > 100000) {
    return bad("durable depth must be 0 (the default) or in [1, 100000]");
  }
  if (delay_ms > 0.0 && std::find(std::begin(kCoreStageTypes), std::end(kCoreStageTypes),
                                  delay_stage) == std::end(kCoreStageTypes)) {
    return bad("the delayed stage must be integrate, update, query or select");
  }
  if (shm_sensors_only && !shared_memory) return bad("--shm-sensors-only needs --shm");
  if (warmup_frames < 0 || warmup_frames >= frames) {
    return bad("warmup frames must be in [0, frames)");
  }
  for (int k : drop_frames) {
    if (k < 0 || k >= frames) return bad("a dropped frame must be in [0, frames)");
  }
  return Status::ok();
}

LatencyStats latencyStats(std::vector<std::int64_t> lat, int sent) {
  LatencyStats s;
  s.sent = sent;
  s.received = static_cast<int>(lat.size());
  s.lost = std::max(0, sent - s.received);
  if (lat.empty()) return s;
  std::sort(lat.begin(), lat.end());
  auto at = [&](double q) {
    // Nearest rank: the smallest value with at least q of the samples at or below it.
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(lat.size())));
    return static_cast<double>(lat[std::clamp<std::size_t>(rank, 1, lat.size()) - 1]) / 1e6;
  };
  s.min_ms = static_cast<double>(lat.front()) / 1e6;
  s.p50_ms = at(0.5);
  s.p90_ms = at(0.9);
  s.p99_ms = at(0.99);
  s.max_ms = static_cast<double>(lat.back()) / 1e6;
  double sum = 0.0;
  for (std::int64_t v : lat) sum += static_cast<double>(v);
  s.mean_ms = sum / static_cast<double>(lat.size()) / 1e6;
  return s;
}

Expected<LayoutReport> runLatencyLayout(const LatencyBenchConfig& config, BenchLayout layout,
                                        const std::string& file) {
  if (Status s = config.validate(); !s) return s;
  if (layout == BenchLayout::kInProcess) return runInProcess(config);
  if (layout == BenchLayout::kFile && !fs::exists(file)) {
    return Status(ErrorCode::kIo, "layout file '" + file + "' not found");
  }
  if (config.cyclone_config.empty() || !fs::exists(config.cyclone_config)) {
    return Status(ErrorCode::kIo, "Cyclone config '" + config.cyclone_config + "' not found");
  }
  return runDds(config, layout, file);
}

void measureDdsperf(const LatencyBenchConfig& config, std::vector<HopFigure>& hops) {
  const std::string uri = "file://" + config.cyclone_config;
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  std::map<long, double> by_size;
  for (HopFigure& h : hops) {
    const long bytes = std::max(16L, static_cast<long>(h.bytes) / 8 * 8);
    if (!by_size.count(bytes)) {
      // ping/pong on one host; the mean round trip over 4 s, halved (one way).
      // With malloc_keep the stage processes keep big blocks on the heap: ddsperf gets the
      // same allocator settings (GLIBC_TUNABLES), so the ratio compares like with like.
      const std::string env = config.malloc_keep
                                  ? "GLIBC_TUNABLES=glibc.malloc.mmap_threshold=" +
                                        std::to_string(host::kMallocKeepMmapThresholdBytes) +
                                        ":glibc.malloc.trim_threshold=" +
                                        std::to_string(host::kMallocKeepTrimThresholdBytes) + " "
                                  : "";
      const std::string cmd = env + "ddsperf -i 8 -D 6 pong >/dev/null 2>&1 & sleep 0.5; " + env +
                              "ddsperf -i 8 -D 4 ping 10Hz size " + std::to_string(bytes) +
                              " 2>&1 | grep -oE 'mean [0-9.]+us' | tail -1; wait";
      double us = 0.0;
      if (FILE* p = popen(cmd.c_str(), "r")) {
        char buf[128] = {};
        if (std::fgets(buf, sizeof buf, p) != nullptr) us = std::atof(buf + 5) / 2.0;
        pclose(p);
      }
      by_size[bytes] = us;
    }
    h.ddsperf_us = by_size[bytes];
  }
}

std::string formatLayoutReport(const LatencyBenchConfig& c, const LayoutReport& r) {
  std::ostringstream o;
  char line[512];
  const char* name = r.name.c_str();
  auto stat = [&](const char* what, const LatencyStats& s) {
    std::snprintf(line, sizeof line,
                  "%-11s obs -> %-10s %3d/%-3d lost %-3d min %7.2f  p50 %7.2f  p90 %7.2f  p99 "
                  "%7.2f  max %7.2f ms\n",
                  name, what, s.received, s.sent, s.lost, s.min_ms, s.p50_ms, s.p90_ms, s.p99_ms,
                  s.max_ms);
    o << line;
  };
  stat("S_comb", r.to_combined);
  stat("candidates", r.to_candidates);
  for (const auto& p : r.processes) {
    std::snprintf(line, sizeof line,
                  "%-11s process %-36s cpu %6.1f ms/frame (%4.1f %% of the %.0f ms period), peak "
                  "RSS %6.0f MiB\n",
                  name, p.name.c_str(), p.cpu_ms_per_frame, 100.0 * p.period_share, c.periodMs(),
                  p.peak_rss_mib);
    o << line;
  }
  o << runtime::formatHealthTable(r.stages);
  if (r.timeline.frame > 0) {
    std::snprintf(line, sizeof line,
                  "%-11s frame %llu (median candidates latency), ms from its stamp:", name,
                  static_cast<unsigned long long>(r.timeline.frame));
    o << line;
    for (const auto& span : r.timeline.stages) {
      std::snprintf(line, sizeof line, "  %s %.2f-%.2f", span.stage.c_str(), span.start_ms,
                    span.end_ms);
      o << line;
    }
    std::snprintf(line, sizeof line, "  S_comb back %.2f, candidates back %.2f\n",
                  r.timeline.combined_ms, r.timeline.candidates_ms);
    o << line;
  }
  for (const auto& h : r.hops) {
    std::snprintf(line, sizeof line,
                  "%-11s hop %-20s into %-11s n %4d  p50 %9.1f us (queue %7.1f, write %7.1f, "
                  "take+decode %7.1f)  p99 %9.1f us  %10.0f B/msg",
                  name, h.topic.c_str(), h.into.c_str(), h.n, h.p50_us, h.send_queue_p50_us,
                  h.send_write_p50_us, h.take_decode_p50_us, h.p99_us, h.bytes);
    o << line;
    if (h.ddsperf_us > 0.0) {
      std::snprintf(line, sizeof line, "  ddsperf %8.1f us (x%.1f)", h.ddsperf_us,
                    h.p50_us / h.ddsperf_us);
      o << line;
    }
    o << "\n";
  }
  return o.str();
}

nlohmann::json benchReportToJson(const LatencyBenchConfig& c,
                                 const std::vector<LayoutReport>& reports) {
  nlohmann::json j;
  j["config"] = {{"frames", c.frames},
                 {"warmup_frames", c.warmup_frames},
                 {"rate_hz", c.rate_hz},
                 {"period_ms", c.periodMs()},
                 {"map_size", c.map_size},
                 {"feature_dim", c.feature_dim},
                 {"queries", c.queries},
                 {"image", std::to_string(c.width_px) + "x" + std::to_string(c.height_px)},
                 {"patch_grid", std::to_string(c.patch_rows) + "x" + std::to_string(c.patch_cols)},
                 {"release", c.release},
                 {"shared_memory", c.shared_memory},
                 {"shared_memory_sensors_only", c.shm_sensors_only},
                 {"send_thread_per_topic", !c.one_send_thread},
                 {"malloc_keep", c.malloc_keep},
                 {"durable_depth", benchBridgeOptions(c).durable_depth}};
  if (c.delay_ms > 0.0) j["config"]["test_delay"] = {{"stage", c.delay_stage}, {"ms", c.delay_ms}};
  if (!c.drop_frames.empty()) j["config"]["test_drop_frames"] = c.drop_frames;
  if (c.recorded) {
    j["config"]["replay"] = {{"file", c.replay_path}, {"recorded_frames", c.recorded->size()}};
  }
  j["layouts"] = nlohmann::json::array();
  for (const auto& r : reports) {
    nlohmann::json l;
    l["layout"] = r.name;
    l["obs_to_combined"] = statsJson(r.to_combined);
    l["obs_to_candidates"] = statsJson(r.to_candidates);
    l["per_frame_obs_to_combined_ms"] = r.per_frame_combined_ms;
    l["processes"] = nlohmann::json::array();
    for (const auto& p : r.processes) {
      l["processes"].push_back({{"name", p.name},
                                {"cpu_ms_per_frame", p.cpu_ms_per_frame},
                                {"period_share", p.period_share},
                                {"peak_rss_mib", p.peak_rss_mib}});
    }
    l["stages"] = healthToJson(r.stages);
    l["hops"] = nlohmann::json::array();
    for (const auto& h : r.hops) {
      l["hops"].push_back({{"topic", h.topic},
                           {"into", h.into},
                           {"n", h.n},
                           {"p50_us", h.p50_us},
                           {"p99_us", h.p99_us},
                           {"bytes", h.bytes},
                           {"ddsperf_us", h.ddsperf_us},
                           {"take_decode_p50_us", h.take_decode_p50_us},
                           {"send_queue_p50_us", h.send_queue_p50_us},
                           {"send_write_p50_us", h.send_write_p50_us}});
    }
    if (r.timeline.frame > 0) {
      nlohmann::json spans = nlohmann::json::array();
      for (const auto& span : r.timeline.stages) {
        spans.push_back(
            {{"stage", span.stage}, {"start_ms", span.start_ms}, {"end_ms", span.end_ms}});
      }
      l["timeline"] = {{"frame", r.timeline.frame},
                       {"stages", spans},
                       {"combined_back_ms", r.timeline.combined_ms},
                       {"candidates_back_ms", r.timeline.candidates_ms}};
    }
    j["layouts"].push_back(l);
  }
  return j;
}

}  // namespace divnav::cli
