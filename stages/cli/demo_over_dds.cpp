#include "demo_over_dds.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/dataflow/action_msg.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/detections_msg.hpp"
#include "divnav/dataflow/ground_truth_msg.hpp"
#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/layers_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/mission_status_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage_thread.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/health_monitor.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/eval/episode_scorer.hpp"
#include "divnav/graph/mission_stage.hpp"
#include "divnav/host/cyclone_config.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/record/recorder.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/shutdown.hpp"
#include "divnav/sim/sim_random.hpp"
#include "netns_link.hpp"
#include "text_file.hpp"

#ifndef DIVNAV_DEFAULT_DDS_CONFIG
#define DIVNAV_DEFAULT_DDS_CONFIG ""
#endif

namespace divnav::cli {

namespace fs = std::filesystem;
using namespace dataflow;

namespace {

using Clock = std::chrono::steady_clock;

/// A stage's seed: the same 64-bit seed the lockstep runner derives (eval::runEpisode), so every
/// simulated component draws the same noise in both modes.
std::uint64_t seedKey(std::uint64_t seed, const char* tag) { return sim::deriveSeed(seed, tag); }

/// Two hosts: the robot keeps the sensors' side of the graph and the map (what must run where
/// the camera is, and the map's checkpoint next to it); the offboard PC the language side and
/// everything after the map.
const char* hostOfStage(const std::string& type) {
  for (const char* robot : {"sim", "encode", "detect", "integrate", "update"}) {
    if (type == robot) return "robot";
  }
  return "offboard";
}

/// The layout: one process per stage. The simulator renders a frame per period once the action
/// answering the previous one is in (step_on_action, as a benchmark simulator steps); every other
/// stage is released by the arrival of its input, so a frame's way through the graph takes what
/// its compute and hops take, not a chain of phase offsets. (--release timer: the old fixed
/// phases spread over the period in pipeline order.)
///
/// Two hosts (o.two_hosts, `link` set): each process gets the host its stage runs on in a split
/// robot | offboard deployment, the layout a `network:` map instead of a Cyclone config, with a
/// lease longer than the partition (a cut shorter than the lease is packet loss that the reliable
/// protocol repairs; a longer one is a disconnect, docs/deploy.md), and the waits for inputs
/// outlast the partition.
YAML::Node makeLayout(const eval::GeneratedEpisode& gen, const eval::EpisodeRunConfig& rc,
                      const DemoDdsOptions& o, const std::string& dir, int domain,
                      const std::string& cyclone, const NetnsLinkSpec* link, int lease_ms) {
  const double period = o.period_ms;
  const double partition_wait_ms = o.partition_s > 0 ? o.partition_s * 1000.0 + lease_ms : 0.0;
  const bool by_input = o.release == "input";
  // sim, encode, detect, integrate, update, query, (blend), select, mission.
  auto phase = [&](int slot) { return period * slot / 9.0; };
  const std::string scene = dir + "/scene.json";
  YAML::Node map;  // the runner's map exactly (eval may change its size and cell)
  map["preset"] = "sim";
  map["size_x"] = rc.map.grid.size_x;
  map["size_y"] = rc.map.grid.size_y;
  map["cell_size_m"] = rc.map.grid.cell_size_m;
  map["feature_dim"] = rc.map.feature_dim;
  auto stage = [&](const char* type, int slot) {
    YAML::Node s;
    s["type"] = type;
    s["period_ms"] = period;
    if (by_input) {
      s["release"] = "input";
      // A frame waits this long for what it depends on (the query set of a new instruction,
      // a verdict) before a stage goes on without it: far above any hop, so a wait that runs
      // out means a stage is stalled or dead (counted stale, logged).
      s["max_wait_ms"] = std::max(5000.0, 20.0 * period) + partition_wait_ms;
    } else {
      s["phase_ms"] = phase(slot);
    }
    return s;
  };
  std::vector<YAML::Node> stages;
  {
    YAML::Node s = stage("sim", 0);
    s["scene_path"] = scene;
    s["episodes_path"] = dir + "/episode.json";
    s["generate_episode"] = false;
    s["episode_index"] = 0;
    s["width_px"] = rc.image_px;
    s["height_px"] = rc.image_px;
    s["noise_seed"] = seedKey(rc.noise_seed, "renderer");
    s["publish_ground_truth"] = true;
    s["latest_action_only"] = true;  // wall clock: a late action is superseded, not queued
    if (by_input) {
      // One frame per period at most, each after the action answering the previous one (two
      // periods without one: the next frame anyway, counted late).
      s["step_on_action"] = true;
      s["first_query_epoch"] = 1;  // the mission starts with its first instruction
      s["min_period_ms"] = period;
    }
    stages.push_back(s);
  }
  {
    YAML::Node s = stage("encode", 1);
    s["scene_path"] = scene;
    s["dim"] = rc.map.feature_dim;
    s["noise_seed"] = seedKey(rc.noise_seed, "encoder");
    stages.push_back(s);
  }
  {
    YAML::Node s = stage("detect", 2);
    s["scene_path"] = scene;
    s["seed"] = seedKey(rc.noise_seed, "detector");
    stages.push_back(s);
  }
  {
    YAML::Node s = stage("decompose", 0);
    s["scene_path"] = scene;
    s["dim"] = rc.map.feature_dim;
    s["noise_seed"] = seedKey(rc.noise_seed, "encoder");
    stages.push_back(s);
  }
  {
    YAML::Node s = stage("validate", 7);
    s["backend"] = "sim";
    s["scene_path"] = scene;
    s["false_reject_rate"] = rc.validator_false_reject;
    s["false_accept_rate"] = rc.validator_false_accept;
    s["seed"] = seedKey(rc.noise_seed, "validator");
    stages.push_back(s);
  }
  // The core stages; the query stage publishes S_comb itself (no blend process), slot 6 stays
  // free so the timer schedule keeps its phases.
  const std::pair<const char*, int> core[] = {
      {"integrate", 3}, {"update", 4}, {"query", 5}, {"select", 7}};
  for (const auto& [type, slot] : core) {
    YAML::Node s = stage(type, slot);
    s["map"] = YAML::Clone(map);
    if (std::string(type) == "integrate") {
      s["blur_radius_m"] = rc.integration.blur_radius_m;
      s["blur_depth_factor"] = rc.integration.depth_factor;
    }
    if (std::string(type) == "query") s["alpha"] = rc.blend_alpha;
    stages.push_back(s);
  }
  {
    YAML::Node s = stage("mission", 8);
    s["map"] = YAML::Clone(map);
    std::string joined;
    for (const auto& t : gen.episode.targets) joined += (joined.empty() ? "" : "|") + t.instruction;
    s["instructions"] = joined;
    s["method"] = graph::missionMethodName(rc.method);
    s["query_scope"] = queryScopeName(rc.query_scope);
    s["validation"] = rc.validation;
    s["end_unsatisfiable"] = rc.unsatisfiable.enabled;
    s["unsatisfiable_margin"] = rc.unsatisfiable.margin;
    s["unsatisfiable_window_steps"] = rc.unsatisfiable.window_steps;
    s["unsatisfiable_max_growth"] = rc.unsatisfiable.max_growth;
    s["unsatisfiable_min_steps"] = rc.unsatisfiable.min_steps;
    s["step_budget"] = rc.step_budget;
    s["continue_after_not_found"] = rc.protocol == eval::Protocol::kRealWorld;
    stages.push_back(s);
  }
  YAML::Node layout;
  layout["name"] = "demo";
  layout["restart_limit"] = 1;
  layout["stop_timeout_ms"] = 5000;
  layout["dds"]["domain"] = domain;
  if (link == nullptr) {
    layout["dds"]["config"] = cyclone;
  } else {
    YAML::Node net;
    net["socket_buffers"] = "best_effort";
    net["lease_ms"] = lease_ms;
    net["hosts"]["robot"]["address"] = link->addr_a;
    net["hosts"]["robot"]["interface"] = link->if_a;
    net["hosts"]["offboard"]["address"] = link->addr_b;
    net["hosts"]["offboard"]["interface"] = link->if_b;
    layout["network"] = net;
  }
  for (const auto& s : stages) {
    YAML::Node p;
    const std::string type = s["type"].as<std::string>();
    p["name"] = type;
    if (link != nullptr) p["host"] = hostOfStage(type);
    p["stages"].push_back(s);
    layout["processes"].push_back(p);
  }
  return layout;
}

/// `divnav launch LAYOUT` as a child in its own process group (a terminal's Ctrl-C reaches only
/// the demo, which stops the launcher), SIGINT to it if the demo dies, output to `log`.
/// `prefix`: {"ip", "netns", "exec", NS} to start it in a namespace; `host`: --host.
Expected<pid_t> spawnLauncher(const std::vector<std::string>& prefix, const std::string& layout,
                              const std::string& work_dir, const std::string& host,
                              const std::string& log) {
  std::vector<std::string> args = prefix;
  for (const std::string& a :
       {host::thisExecutable(), std::string("launch"), layout, std::string("--work-dir"), work_dir})
    args.push_back(a);
  if (!host.empty()) {
    args.push_back("--host");
    args.push_back(host);
  }
  if (args[0].find('/') == std::string::npos) {  // resolved before fork: exec only after it
    for (const char* dir : {"/usr/sbin/", "/usr/bin/", "/sbin/", "/bin/"}) {
      if (::access((dir + args[0]).c_str(), X_OK) == 0) {
        args[0] = dir + args[0];
        break;
      }
    }
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status(ErrorCode::kIo, "cannot open '" + log + "'");
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    return Status(ErrorCode::kInternal, "fork failed");
  }
  if (pid == 0) {  // only async-signal-safe calls until exec
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGINT);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

/// SIGINT to the launcher (it stops every process: SIGTERM, SIGKILL after stop_timeout_ms), then
/// SIGKILL to its process group if it is still there after `timeout_s`. Returns its exit status.
int stopLauncher(pid_t pid, double timeout_s) {
  int status = 0;
  if (::waitpid(pid, &status, WNOHANG) == pid) return status;
  ::kill(pid, SIGINT);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  spdlog::warn("demo: the launcher did not stop within {} s; killing its process group", timeout_s);
  ::kill(-pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return status;
}

}  // namespace

Expected<eval::EpisodeResult> runEpisodeOverDds(const eval::GeneratedEpisode& gen,
                                                const eval::EpisodeRunConfig& rc,
                                                const DemoDdsOptions& o, eval::EpisodeTrace* trace,
                                                const eval::StatusCallback& on_status,
                                                DemoDdsInfo* info) {
  const auto t0 = Clock::now();
  const sim::Scene& scene = *gen.scene;
  const sim::Episode& episode = gen.episode;
  const int n_targets = static_cast<int>(episode.targets.size());
  if (n_targets == 0) return Status(ErrorCode::kInvalidArgument, "demo: episode without targets");
  if (!(o.period_ms >= 20.0)) return Status(ErrorCode::kInvalidArgument, "--period-ms >= 20");
  const std::string dir = fs::absolute(o.out_dir).lexically_normal().string();

  // Scene and episode files for the scene-backed stages.
  if (Status s = sim::saveScene(scene, dir + "/scene.json"); !s) return s;
  if (Status s = sim::saveEpisodes({episode}, dir + "/episode.json"); !s) return s;

  // A run of our own: fresh discovery tag (inherited by the launcher) and domain id.
  std::string cyclone;
  if (!o.two_hosts) {
    cyclone = o.dds_config;
    if (cyclone.empty()) {
      if (const char* env = std::getenv("DIVNAV_DDS_CONFIG"); env != nullptr) cyclone = env;
    }
    if (cyclone.empty()) cyclone = DIVNAV_DEFAULT_DDS_CONFIG;
    if (cyclone.empty() || !fs::exists(cyclone)) {
      return Status(ErrorCode::kInvalidArgument,
                    "demo: no Cyclone config (pass --dds-config deploy/cyclone/loopback.xml)");
    }
    cyclone = fs::absolute(cyclone).string();
  }
  std::random_device rd;
  const std::string tag = "divnav-demo-" + std::to_string(::getpid()) + "-" + std::to_string(rd());
  const int domain = 1 + static_cast<int>((static_cast<unsigned>(::getpid()) + rd()) % 200);
  ::setenv("DIVNAV_DDS_TAG", tag.c_str(), 1);

  DemoDdsInfo local_info;
  DemoDdsInfo& inf = info ? *info : local_info;
  inf.two_hosts = o.two_hosts;

  // Two hosts: the namespaces first (the layout names their interfaces and addresses).
  std::unique_ptr<NetnsLink> link;
  int lease_ms = 0;
  if (o.two_hosts) {
    NetnsLink::removeStale("dvrobot");
    NetnsLink::removeStale("dvoffboard");
    NetnsLinkSpec spec;
    spec.ns_a = "dvrobot" + std::to_string(::getpid());
    spec.ns_b = "dvoffboard" + std::to_string(::getpid());
    auto made = NetnsLink::create(spec);
    if (!made) {
      return Status(
          made.status().code(),
          "demo --two-hosts: cannot make the two network namespaces: " + made.status().message());
    }
    link = std::move(*made);
    // Longer than the partition: the cut is then packet loss the reliable protocol repairs.
    lease_ms = o.lease_ms > 0 ? o.lease_ms
                              : std::max(2000, static_cast<int>(o.partition_s * 1000.0) + 5000);
    inf.two_host.robot_ns = spec.ns_a;
    inf.two_host.offboard_ns = spec.ns_b;
    inf.two_host.lease_ms = lease_ms;
  }

  const YAML::Node layout =
      makeLayout(gen, rc, o, dir, domain, cyclone, link ? &link->spec() : nullptr, lease_ms);
  const std::string layout_path = dir + "/layout.yaml";
  {
    YAML::Emitter em;
    em << layout;
    std::ofstream out(layout_path);
    out << "# divnav demo (SIMULATION): one process per stage over DDS; run by `divnav demo`.\n"
        << em.c_str() << "\n";
    if (!out) return Status(ErrorCode::kIo, "cannot write '" + layout_path + "'");
  }
  inf.domain = domain;
  inf.tag = tag;
  inf.layout_path = layout_path;
  inf.log_path = dir + (o.two_hosts ? "/launch-robot.log" : "/launch.log");
  if (o.two_hosts) inf.offboard_log_path = dir + "/launch-offboard.log";
  inf.processes = static_cast<int>(layout["processes"].size());

  // The monitor (on the robot's side with two hosts): our own bus whose topics are all bridged
  // from DDS. Its Cyclone threads start in the namespace the domain is made in.
  std::string monitor_xml;
  std::unique_ptr<NetnsScope> in_robot_ns;
  if (o.two_hosts) {
    auto net = host::parseNetworkConfig(layout["network"]);
    if (!net) return net.status();
    auto xml = host::cycloneConfigXml(*net, "robot");
    if (!xml) return xml.status();
    monitor_xml = std::move(*xml);
    auto scope = NetnsScope::enter(inf.two_host.robot_ns);
    if (!scope) return scope.status();
    in_robot_ns = std::move(*scope);
  } else {
    monitor_xml = readTextFile(cyclone);
  }
  auto dom = dds::Domain::create(static_cast<dds_domainid_t>(domain), monitor_xml);
  if (!dom) return dom.status();
  auto participant = dds::Participant::create(static_cast<dds_domainid_t>(domain));
  in_robot_ns.reset();  // this thread back home; Cyclone's stay in the robot's namespace
  if (!participant) return participant.status();
  Bus bus;
  Subscription<MissionStatusMsg> status_in;
  Subscription<GroundTruthMsg> gt_in;
  Subscription<ObservationMsg> obs_in;
  Subscription<QuerySetMsg> qs_in;
  Subscription<MapWindowMsg> sim_in, comb_in;
  for (Status s : {bus.subscribe(status_in, topics::kMissionStatus, Delivery::kQueue),
                   bus.subscribe(gt_in, topics::kGroundTruth, Delivery::kLatest),
                   bus.subscribe(obs_in, topics::kObservation, Delivery::kLatest),
                   bus.subscribe(qs_in, topics::kQuerySet, Delivery::kLatest),
                   bus.subscribe(sim_in, topics::kSimilarity, Delivery::kQueue),
                   bus.subscribe(comb_in, topics::kCombined, Delivery::kQueue)}) {
    if (!s) return s;
  }
  bridge::BridgeOptions bo;
  bo.sensor_deadline_ms = std::max<std::int64_t>(2500, static_cast<std::int64_t>(o.period_ms * 4));
  auto bridges = bridge::BridgeSet::attach(bus, *participant, bo, nullptr);
  if (!bridges) return bridges.status();
  auto health = dds::HealthMonitor::create(*participant);
  if (!health) return health.status();
  std::unique_ptr<record::Recorder> recorder;
  if (!o.record_path.empty()) {
    record::RecordOptions ro;
    ro.out_path = o.record_path;
    ro.topics = o.record_topics;
    auto rec = record::Recorder::start(*participant, ro);
    if (!rec) return rec.status();
    recorder = std::move(*rec);
  }
  bus.freeze();
  if (Status s = (*bridges)->start(); !s) return s;

  runtime::installShutdownHandlers();
  // One launcher (two with two hosts, each `--host` in its namespace).
  struct Side {
    pid_t pid = -1;
    std::string host, log;
  };
  std::vector<Side> sides;
  if (o.two_hosts) {
    sides.push_back({-1, "robot", inf.log_path});
    sides.push_back({-1, "offboard", inf.offboard_log_path});
  } else {
    sides.push_back({-1, "", inf.log_path});
  }
  for (std::size_t i = 0; i < sides.size(); ++i) {
    const std::vector<std::string> prefix =
        link ? link->execPrefix(i == 1) : std::vector<std::string>{};
    auto spawned = spawnLauncher(
        prefix, layout_path, dir + (sides[i].host.empty() ? "/launch" : "/launch-" + sides[i].host),
        sides[i].host, sides[i].log);
    if (!spawned) {
      for (const Side& sd : sides) {
        if (sd.pid > 0) stopLauncher(sd.pid, 30.0);
      }
      (*bridges)->stop();
      return spawned.status();
    }
    sides[i].pid = *spawned;
  }
  if (!o.quiet) {
    if (o.two_hosts) {
      std::printf(
          "demo: TWO HOSTS SIMULATED on this machine: network namespaces %s (robot, %s) and %s "
          "(offboard, %s) joined by a veth pair\n",
          link->spec().ns_a.c_str(), link->spec().addr_a.c_str(), link->spec().ns_b.c_str(),
          link->spec().addr_b.c_str());
    }
    std::printf(
        "demo: %d processes over DDS (domain %d, tag %s, period %.0f ms); layout %s, log %s%s%s\n",
        inf.processes, domain, tag.c_str(), o.period_ms, layout_path.c_str(), inf.log_path.c_str(),
        o.two_hosts ? " and " : "", inf.offboard_log_path.c_str());
  }
  std::fflush(stdout);

  // --- evaluation: the one scoring of both runners (eval/episode_scorer.hpp) -------------------
  eval::EpisodeTrace local_trace;
  eval::EpisodeTrace& tr = trace ? *trace : local_trace;
  // Dense S_i / S_comb per query id (windows of a new query never overwrite the maps of the
  // previous one).
  std::map<std::uint64_t, std::vector<float>> s_i, s_comb;
  eval::EpisodeScorer scorer(scene, episode, rc, sim::AgentConfig{}, &tr,
                             [&](int index, std::uint64_t query_id, const eval::TargetResult& r) {
                               auto& t = tr.targets[static_cast<std::size_t>(index)];
                               t.s_comb = s_comb[query_id];
                               t.s_i = s_i[query_id];
                               t.query_texts = r.query_set;
                             });
  bool finished = false;
  TwoHostInfo& th = inf.two_host;
  std::uint64_t newest_frame = 0, status_seq = 0;
  std::int64_t link_down_ns = 0, link_up_ns = 0;
  Status partition_error = Status::ok();

  const double limit_s =
      o.time_limit_s > 0
          ? o.time_limit_s
          : n_targets * (rc.step_budget + 100) * o.period_ms / 1000.0 + 60.0 + o.partition_s;
  inf.end_reason = "time limit";
  for (;;) {
    if (runtime::shutdownRequested()) {
      inf.end_reason = "interrupted";
      break;
    }
    if (std::chrono::duration<double>(Clock::now() - t0).count() > limit_s) break;
    bool exited = false;
    for (Side& sd : sides) {
      int wstatus = 0;
      if (sd.pid > 0 && ::waitpid(sd.pid, &wstatus, WNOHANG) == sd.pid) {
        sd.pid = -1;
        exited = true;
      }
    }
    if (exited) {
      inf.end_reason = "launcher exited";
      break;
    }
    scorer.onGroundTruth(gt_in.take());
    auto obs = obs_in.take();
    const std::int64_t now = runtime::monotonicNowNs();
    if (obs) {
      newest_frame = std::max<std::uint64_t>(newest_frame, obs->header.source_seq);
      if (link_up_ns > 0 && th.graph_recovered_ms < 0) {
        th.graph_recovered_ms = static_cast<double>(now - link_up_ns) / 1e6;
      }
    }
    scorer.onObservation(std::move(obs));
    health->poll();
    bool from_offboard = false;
    if (auto q = qs_in.take()) {
      scorer.onQuerySet(*q);
      from_offboard = true;
    }
    while (auto w = sim_in.take()) {
      applyWindow(*w, s_i[w->query_id]);
      from_offboard = true;
    }
    while (auto w = comb_in.take()) {
      applyWindow(*w, s_comb[w->query_id]);
      from_offboard = true;
    }
    while (auto st = status_in.take()) {
      if (status_seq > 0 && st->header.seq > status_seq + 1) {
        th.status_gaps += st->header.seq - status_seq - 1;
      }
      status_seq = std::max(status_seq, st->header.seq);
      from_offboard = true;
      if (on_status) on_status(*st);
      if (st->finished) finished = true;
      scorer.onStatus(*st);
    }
    if (from_offboard && link_up_ns > 0 && th.link_recovered_ms < 0) {
      th.link_recovered_ms = static_cast<double>(now - link_up_ns) / 1e6;
    }
    // The partition: the veth cut once the frame is reached, restored after partition_s.
    if (link && o.partition_s > 0) {
      const bool cut =
          link_down_ns == 0 && newest_frame >= static_cast<std::uint64_t>(o.partition_at_frame);
      const bool restore = link_down_ns > 0 && link_up_ns == 0 &&
                           now - link_down_ns >= static_cast<std::int64_t>(o.partition_s * 1e9);
      if (cut || restore) {
        if (Status s = link->setLinkUp(restore); !s) {
          partition_error = s;
          inf.end_reason = "partition failed";
          break;
        }
        const std::int64_t t = runtime::monotonicNowNs();
        if (cut) {
          link_down_ns = t;
          th.cut_at_frame = newest_frame;
        } else {
          link_up_ns = t;
          th.partitioned = true;
          th.down_ms = static_cast<double>(link_up_ns - link_down_ns) / 1e6;
        }
        if (!o.quiet) {
          std::printf("demo: link robot <-> offboard %s at frame %llu\n", cut ? "CUT" : "UP again",
                      static_cast<unsigned long long>(newest_frame));
        }
      }
    }
    if (finished) {
      inf.end_reason = "mission finished";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  scorer.endRunning(inf.end_reason == "mission finished" ? "terminated_not_found"
                    : inf.end_reason == "interrupted"    ? "interrupted"
                                                         : "episode_cap");
  eval::EpisodeResult result = std::move(scorer.result());
  if (!o.quiet)
    std::printf("demo: %s after %.1f s; stopping the processes\n", inf.end_reason.c_str(),
                std::chrono::duration<double>(Clock::now() - t0).count());
  std::fflush(stdout);
  if (link && link_down_ns > 0 && link_up_ns == 0) (void)link->setLinkUp(true);
  bool clean_exit = true;
  int launcher_status = 0;
  for (Side& sd : sides) {
    if (sd.pid <= 0) continue;
    launcher_status = stopLauncher(sd.pid, 30.0);
    clean_exit = clean_exit && WIFEXITED(launcher_status) && WEXITSTATUS(launcher_status) == 0;
  }
  // The processes publish their final counters as they stop.
  health->poll();
  if (recorder) {
    auto rec = recorder->stop();
    if (!rec) return rec.status();
    for (const auto& [t, n] : rec->messages) inf.recorded_messages += n;
    inf.recorded_bytes = rec->bytes;
  }
  tr.health = health->rows();
  (*bridges)->stop(200);
  // Hop latency of what this monitor received, by the host that wrote it.
  const std::pair<topics::TopicName, const char*> received[] = {
      {topics::kObservation, "sim"},    {topics::kGroundTruth, "sim"},
      {topics::kQuerySet, "decompose"}, {topics::kSimilarity, "query"},
      {topics::kCombined, "query"},     {topics::kMissionStatus, "mission"}};
  for (const auto& [t, writer] : received) {
    const bridge::TopicBridge* b = (*bridges)->find(t.name);
    if (b == nullptr || b->isWriter()) continue;
    const bridge::HopSummary h = b->hopSummary();
    inf.hops.push_back({t.name, o.two_hosts ? hostOfStage(writer) : "localhost", h.count, h.p50_us,
                        h.p99_us, h.max_us, h.mean_bytes});
  }

  if (scorer.endFrame() > 0) {
    // As eval::runEpisode counts steps: the frames until the one the last target ended on.
    result.total_steps = static_cast<int>(scorer.endFrame()) - 1;
  } else {
    for (const auto& r : result.targets) result.total_steps += r.steps;
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!partition_error) return partition_error;
  if (inf.end_reason == "launcher exited") {
    return Status(ErrorCode::kInternal,
                  "demo: the launcher exited before the mission finished; see " + inf.log_path);
  }
  if (!clean_exit) {
    spdlog::warn("demo: a launcher did not exit cleanly (status {}); see {}", launcher_status,
                 inf.log_path);
  }
  return result;
}

}  // namespace divnav::cli
