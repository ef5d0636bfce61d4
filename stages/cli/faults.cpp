#include "faults.hpp"

#include <fcntl.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "bench_latency.hpp"
#include "divnav/bridge/bridge.hpp"
#include "divnav/core/fnv1a.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/map_tile_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/health_monitor.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/map/map_checkpoint.hpp"
#include "divnav/runtime/clock.hpp"
#include "netns_link.hpp"
#include "proc_stats.hpp"
#include "run_tool.hpp"
#include "synthetic_stream.hpp"
#include "text_file.hpp"

extern char** environ;

namespace divnav::cli {

using namespace dataflow;
namespace fs = std::filesystem;

namespace {

constexpr double kHealthPeriodMs = 100.0;
/// Health silence: this many health periods without a sample from a stage.
constexpr double kSilencePeriods = 3.0;

std::int64_t nowNs() { return runtime::monotonicNowNs(); }
double msSince(std::int64_t t0, std::int64_t t1) { return static_cast<double>(t1 - t0) / 1e6; }

// ---- the scenarios ------------------------------------------------------------------------

enum class Kind {
  kBaseline,
  kKill,
  kStop,
  kLoss,
  kPartition,
  kSensor,
  kDuplicate,
  kReorder,
  kShimDelay,    ///< The bridge's test shim delays integrate's cell_measurements.
  kShimReorder,  ///< The bridge's test shim reorders them.
  kClockJump,
  kRate,
  kCpu,
  kMemory,
  kDiskReadOnly,
  kDiskReadOnlyAtStart,
  kDiskFull,
};

/// The first words of the failure of a layout that never came up.
constexpr const char* kNotUp = "the layout did not come up";

struct Scenario {
  FaultScenarioInfo info;
  Kind kind = Kind::kBaseline;
  std::string stage;   ///< The stage (and process) the fault hits.
  double value = 0.0;  ///< Loss percent, partition seconds.
};

std::vector<Scenario> coreScenarios() {
  std::vector<Scenario> out;
  auto add = [&](std::string name, std::string family, std::string what, Kind kind,
                 std::string stage = "", double value = 0.0) {
    out.push_back(
        {{std::move(name), std::move(family), std::move(what)}, kind, std::move(stage), value});
  };
  for (const char* s : kCoreStageTypes) {
    add(std::string("kill-") + s, "kill",
        std::string("SIGKILL of the ") + s + " process; the launcher restarts it", Kind::kKill, s);
  }
  for (const char* s : kCoreStageTypes) {
    add(std::string("stop-") + s, "stop",
        std::string("SIGSTOP of the ") + s + " process for the stall time, then SIGCONT",
        Kind::kStop, s);
  }
  for (double pct : {5.0, 20.0, 50.0}) {
    add("loss-" + std::to_string(static_cast<int>(pct)), "loss",
        std::to_string(static_cast<int>(pct)) +
            " % of UDP packets dropped on loopback (nftables) for a third of the run",
        Kind::kLoss, "", pct);
  }
  for (double s : {2.0, 10.0}) {
    add("partition-" + std::to_string(static_cast<int>(s)) + "s", "partition",
        "robot (integrate) and offboard (update, query, select) namespaces cut apart for " +
            std::to_string(static_cast<int>(s)) + " s",
        Kind::kPartition, "", s);
  }
  add("sensor-bad-data", "sensor",
      "NaN / inf / zero / negative depth, all-invalid frames, mismatched intrinsics, NaN and "
      "unnormalised embeddings, non-orthonormal and teleporting poses on the wire",
      Kind::kSensor);
  add("wire-duplicate", "wire", "every frame of a third of the run sent twice", Kind::kDuplicate);
  add("wire-reorder", "wire", "two frames sent newest first", Kind::kReorder);
  add("wire-delay-shim", "wire",
      "the integrate process writes cell_measurements 2 periods late (bridge test shim)",
      Kind::kShimDelay, "integrate");
  add("wire-reorder-shim", "wire",
      "the integrate process writes every 4th cell_measurements message after the next one "
      "(bridge test shim)",
      Kind::kShimReorder, "integrate");
  add("wire-clock-jump", "wire", "frame stamps 30 s in the past, then 30 s in the future",
      Kind::kClockJump);
  add("overload-rate", "overload", "observations at 10x the rate for the stall time", Kind::kRate);
  add("overload-cpu-query", "overload", "the query process held to 10 % of a CPU (cgroup)",
      Kind::kCpu, "query");
  add("memory-limit-update", "memory",
      "the update process's memory limit set below its use (cgroup): killed, restarted",
      Kind::kMemory, "update");
  add("disk-readonly", "disk", "the checkpoint folder is a read-only mount", Kind::kDiskReadOnly,
      "update");
  add("disk-readonly-at-start", "disk",
      "the checkpoint folder's file system is read-only when the stage starts, then fixed",
      Kind::kDiskReadOnlyAtStart, "update");
  add("disk-full", "disk", "the checkpoint folder is a 64 KiB tmpfs that fills up", Kind::kDiskFull,
      "update");
  return out;
}

// ---- tools: commands, isolation -----------------------------------------------------------

Status setLoopbackUp() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return Status(ErrorCode::kIo, "socket: " + std::string(std::strerror(errno)));
  ifreq req{};
  std::strncpy(req.ifr_name, "lo", IFNAMSIZ - 1);
  Status s = Status::ok();
  if (ioctl(fd, SIOCGIFFLAGS, &req) != 0) {
    s = Status(ErrorCode::kIo, "SIOCGIFFLAGS lo: " + std::string(std::strerror(errno)));
  } else {
    req.ifr_flags = static_cast<short>(req.ifr_flags | IFF_UP);
    if (ioctl(fd, SIOCSIFFLAGS, &req) != 0) {
      s = Status(ErrorCode::kIo, "SIOCSIFFLAGS lo: " + std::string(std::strerror(errno)));
    }
  }
  close(fd);
  return s;
}

/// This process (the scenario runner, forked) into its own network and mount namespaces: what it
/// starts sees only its own loopback, and its mounts vanish with it.
Status isolate() {
  if (unshare(CLONE_NEWNET | CLONE_NEWNS) != 0) {
    return Status(ErrorCode::kUnavailable,
                  "unshare(net, mount): " + std::string(std::strerror(errno)) +
                      " (needs root or CAP_SYS_ADMIN)");
  }
  if (mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
    return Status(ErrorCode::kIo, "mount --make-rprivate /: " + std::string(std::strerror(errno)));
  }
  return setLoopbackUp();
}

std::uint64_t netnsInode(pid_t pid) {
  struct stat st {};
  const std::string p =
      "/proc/" + (pid == 0 ? std::string("self") : std::to_string(pid)) + "/ns/net";
  if (stat(p.c_str(), &st) != 0) return 0;
  return static_cast<std::uint64_t>(st.st_ino);
}

/// Processes (other than `except`) whose network namespace is `inode`.
std::vector<pid_t> processesInNetns(std::uint64_t inode, pid_t except) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string n = e.path().filename().string();
    if (n.empty() || !std::all_of(n.begin(), n.end(), ::isdigit)) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(n));
    if (pid == except || pid == getpid()) continue;
    if (netnsInode(pid) == inode) out.push_back(pid);
  }
  return out;
}

// ---- cgroups (v1, as these machines have) ---------------------------------------------------

class Cgroup {
 public:
  /// Makes /sys/fs/cgroup/<controller>/<name>; empty path if it cannot.
  static Expected<Cgroup> create(const std::string& controller, const std::string& name) {
    Cgroup c;
    c.dir_ = fs::path("/sys/fs/cgroup") / controller / name;
    std::error_code ec;
    fs::create_directories(c.dir_, ec);
    if (ec)
      return Status(ErrorCode::kUnavailable, "cgroup " + c.dir_.string() + ": " + ec.message());
    return c;
  }
  Cgroup() = default;
  Cgroup(Cgroup&& o) noexcept : dir_(std::move(o.dir_)) { o.dir_.clear(); }
  Cgroup& operator=(Cgroup&& o) noexcept {
    std::swap(dir_, o.dir_);
    return *this;
  }
  ~Cgroup() { remove(); }
  Status write(const std::string& file, const std::string& value) const {
    std::ofstream out(dir_ / file);
    out << value;
    out.close();
    if (!out) return Status(ErrorCode::kIo, "cannot write " + (dir_ / file).string());
    return Status::ok();
  }
  std::string read(const std::string& file) const { return readTextFile((dir_ / file).string()); }
  Status add(pid_t pid) const { return write("cgroup.procs", std::to_string(pid)); }
  /// Moves what is left to the root group and removes the group.
  void remove() {
    if (dir_.empty()) return;
    std::istringstream procs(read("cgroup.procs"));
    for (std::string pid; procs >> pid;) {
      std::ofstream root(dir_.parent_path() / "cgroup.procs");
      root << pid;
    }
    rmdir(dir_.c_str());
    dir_.clear();
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// ---- the layout under test, started by `divnav launch` --------------------------------------

/// One `divnav launch` child; its output is read by a thread that timestamps every line.
class Launch {
 public:
  Launch() = default;
  Launch(const Launch&) = delete;
  Launch& operator=(const Launch&) = delete;
  ~Launch() { stop(); }

  /// `prefix`: e.g. {"ip", "netns", "exec", NAME} to run it in another namespace.
  Status start(const std::vector<std::string>& prefix, const std::string& layout,
               const std::string& log_path) {
    int fds[2];
    if (pipe(fds) != 0) return Status(ErrorCode::kIo, "pipe");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    std::vector<std::string> args = prefix;
    for (const std::string& a : {host::thisExecutable(), std::string("launch"), layout})
      args.push_back(a);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawnp(&pid_, args[0].c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    if (rc != 0) {
      close(fds[0]);
      pid_ = -1;
      return Status(ErrorCode::kIo, "cannot start " + args[0]);
    }
    log_.open(log_path);
    reader_ = std::thread([this, fd = fds[0]] { readLines(fd); });
    return Status::ok();
  }

  /// The pid the launcher last reported for `process` (-1: none yet).
  pid_t pidOf(const std::string& process) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = pids_.find(process);
    return it == pids_.end() ? -1 : it->second;
  }
  /// When the launcher first reported, at or after `after_ns`, a line containing `text` (0: not).
  std::int64_t lineTime(const std::string& text, std::int64_t after_ns) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [t, line] : lines_) {
      if (t >= after_ns && line.find(text) != std::string::npos) return t;
    }
    return 0;
  }
  int countLines(const std::string& text) const {
    std::lock_guard<std::mutex> lock(mutex_);
    int n = 0;
    for (const auto& l : lines_) n += l.second.find(text) != std::string::npos;
    return n;
  }
  std::vector<pid_t> pids() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<pid_t> out;
    for (const auto& [name, pid] : pids_) out.push_back(pid);
    return out;
  }
  std::map<std::string, pid_t> processPids() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return pids_;
  }
  pid_t pid() const { return pid_; }

  /// SIGTERM (the launcher stops its children), SIGKILL after 15 s. Returns the exit status.
  int stop() {
    int status = 0;
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      const std::int64_t deadline = nowNs() + 15'000'000'000;
      pid_t r = 0;
      while ((r = waitpid(pid_, &status, WNOHANG)) == 0 && nowNs() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (r == 0) {
        ::kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
      }
      pid_ = -1;
    }
    if (reader_.joinable()) reader_.join();
    return status;
  }

 private:
  void readLines(int fd) {
    std::string pending;
    char buf[8192];
    for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;) {
      pending.append(buf, buf + n);
      for (std::size_t eol; (eol = pending.find('\n')) != std::string::npos;) {
        std::string line = pending.substr(0, eol);
        pending.erase(0, eol + 1);
        const std::int64_t t = nowNs();
        log_ << line << "\n";
        std::lock_guard<std::mutex> lock(mutex_);
        // "[launch] started NAME (pid N)"
        const std::string mark = "[launch] started ";
        if (auto at = line.find(mark); at != std::string::npos) {
          const auto open = line.find(" (pid ", at);
          if (open != std::string::npos) {
            const std::string name = line.substr(at + mark.size(), open - at - mark.size());
            pids_[name] = static_cast<pid_t>(std::atol(line.c_str() + open + 6));
          }
        }
        lines_.emplace_back(t, std::move(line));
      }
    }
    log_.flush();
    close(fd);
  }

  pid_t pid_ = -1;
  std::thread reader_;
  std::ofstream log_;
  mutable std::mutex mutex_;  // harness bookkeeping, not a stage's hot path
  std::vector<std::pair<std::int64_t, std::string>> lines_;
  std::map<std::string, pid_t> pids_;
};

// ---- digests ------------------------------------------------------------------------------

struct Fnv {
  std::uint64_t h = kFnv1aOffset;
  void bytes(const void* p, std::size_t n) { h = fnv1a64(p, n, h); }
  template <typename T>
  void vec(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
};

/// The map content of a tile (features, precisions, obstacle; not the bookkeeping versions).
std::uint64_t tileDigest(const MapTileMsg& m) {
  Fnv f;
  f.bytes(&m.tile_index, sizeof m.tile_index);
  f.vec(m.tile.precision);
  f.vec(m.tile.checked_precision);
  f.vec(m.tile.obstacle);
  f.vec(m.tile.features_f32);
  f.vec(m.tile.features_f16);
  return f.h;
}

// ---- the workload driver ------------------------------------------------------------------

/// The harness's end of the graph (inputs out; S_comb, candidates, map tiles and health in),
/// polled by the scenario's one loop.
class Driver {
 public:
  Status connect(const dds::Participant& participant, int max_frames) {
    auto o = bus_.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                            "faults");
    auto q = bus_.advertise<PoseMsg>(topics::kPose.name, topics::kPose.kind, "faults");
    auto p = bus_.advertise<PatchEmbeddingsMsg>(topics::kPatchEmbeddings.name,
                                                topics::kPatchEmbeddings.kind, "faults");
    auto s = bus_.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "faults");
    auto c = bus_.subscribe<MapWindowMsg>(topics::kCombined.name, topics::kCombined.kind,
                                          Delivery::kQueue);
    auto k = bus_.subscribe<CandidatesMsg>(topics::kCandidates.name, topics::kCandidates.kind,
                                           Delivery::kQueue);
    auto t = bus_.subscribe<MapTileMsg>(topics::kMapTiles.name, topics::kMapTiles.kind,
                                        Delivery::kQueue);
    for (Status st :
         {o.status(), q.status(), p.status(), s.status(), c.status(), k.status(), t.status()}) {
      if (!st) return st;
    }
    obs_ = std::move(*o);
    pose_ = std::move(*q);
    patches_ = std::move(*p);
    qset_ = std::move(*s);
    combined_ = std::move(*c);
    candidates_ = std::move(*k);
    tiles_ = std::move(*t);
    auto b = bridge::BridgeSet::attach(bus_, participant, bridge::BridgeOptions{}, nullptr);
    if (!b) return b.status();
    bridges_ = std::move(*b);
    auto h = dds::HealthMonitor::create(participant);
    if (!h) return h.status();
    health_.emplace(std::move(*h));
    bus_.freeze();
    sent_at_.assign(static_cast<std::size_t>(max_frames) + 2, 0);
    stamp_.assign(static_cast<std::size_t>(max_frames) + 2, 0);
    back_at_.assign(static_cast<std::size_t>(max_frames) + 2, 0);
    return bridges_->start();
  }
  ~Driver() {
    if (bridges_) bridges_->stop(200);
  }

  bool matched() const {
    return bridges_->find(topics::kObservation.name)->matched() > 0 &&
           bridges_->find(topics::kPatchEmbeddings.name)->matched() > 0 &&
           bridges_->find(topics::kCombined.name)->matched() > 0 &&
           bridges_->find(topics::kCandidates.name)->matched() > 0;
  }

  void publishQuery(const SyntheticStreamShape& shape) {
    Loan<QuerySetMsg> l = qset_.loan();
    if (!l) return;
    fillSyntheticQuerySet(shape, *l);
    qset_.publish(std::move(l));
  }

  /// What a frame may be made into before it is sent (the sensor and wire faults).
  using Mutation = std::function<void(ObservationMsg&, PatchEmbeddingsMsg&, PoseMsg&)>;

  /// Frame k of the stream as source frame `seq`, stamped now + stamp_offset_ns.
  void publishFrame(const SyntheticStreamShape& shape, int k, std::uint64_t seq,
                    std::int64_t stamp_offset_ns = 0, const Mutation& mutate = nullptr) {
    Loan<ObservationMsg> o = obs_.loan();
    Loan<PatchEmbeddingsMsg> p = patches_.loan();
    Loan<PoseMsg> q = pose_.loan();
    if (!o || !p || !q) return;
    fillSyntheticFrame(shape, k, *o, *p, *q);
    if (mutate) mutate(*o, *p, *q);
    const std::int64_t now = nowNs();
    for (MsgHeader* h : {&o->header, &p->header, &q->header}) {
      h->source_seq = seq;
      h->source_stamp_ns = now + stamp_offset_ns;
    }
    if (seq < sent_at_.size() && sent_at_[seq] == 0) {
      sent_at_[seq] = now;
      stamp_[seq] = now + stamp_offset_ns;
    }
    obs_.publish(std::move(o));
    pose_.publish(std::move(q));
    patches_.publish(std::move(p));
  }

  /// Takes what arrived: S_comb windows, candidates, tiles, health.
  void poll() {
    const std::int64_t now = nowNs();
    while (auto m = combined_.take()) {
      const std::size_t cells = static_cast<std::size_t>(m->grid_size_x) * m->grid_size_y;
      if (m->full || scomb_.size() == cells) {
        scomb_.resize(cells, 0.0f);
        applyWindow(*m, scomb_);
        scomb_complete_ = scomb_complete_ || m->full;
      }
      last_output_ns_ = now;
    }
    while (auto m = candidates_.take()) {
      const std::uint64_t seq = m->header.source_seq;
      if (seq > 0 && seq < back_at_.size() && back_at_[seq] == 0) back_at_[seq] = now;
      // An output carries its source frame's stamp, so its age is true downstream.
      if (seq > 0 && seq < stamp_.size() && m->header.source_stamp_ns != stamp_[seq]) {
        ++restamped_;
      }
      last_output_ns_ = now;
    }
    while (auto m = tiles_.take()) {
      if (!m->isBatchMarker()) tile_digest_[m->tile_index] = tileDigest(*m);
      last_output_ns_ = now;
    }
    health_->poll();
    for (const auto& row : health_->rows()) {
      auto& seen = health_seen_[row.stage];
      const divnav_msg_StageHealth h = health_->latest(row.stage);
      if (h.stamp_ns != seen.stamp_ns) {
        seen.stamp_ns = h.stamp_ns;
        seen.arrival_ns = now;
      }
    }
  }

  /// When the newest health sample of `stage` arrived (0: never).
  std::int64_t healthArrival(const std::string& stage) const {
    auto it = health_seen_.find(stage);
    return it == health_seen_.end() ? 0 : it->second.arrival_ns;
  }
  divnav_msg_StageHealth health(const std::string& stage) const { return health_->latest(stage); }
  std::vector<runtime::HealthRow> healthRows() const { return health_->rows(); }

  std::int64_t sentAt(std::uint64_t seq) const { return seq < sent_at_.size() ? sent_at_[seq] : 0; }
  std::int64_t backAt(std::uint64_t seq) const { return seq < back_at_.size() ? back_at_[seq] : 0; }
  std::int64_t lastOutputNs() const { return last_output_ns_; }
  /// Candidates whose stamp is not their source frame's (an old input passed off as fresh).
  std::uint64_t restamped() const { return restamped_; }

  std::uint64_t mapDigest() const {
    Fnv f;
    for (const auto& [index, d] : tile_digest_) {  // std::map: index order
      f.bytes(&index, sizeof index);
      f.bytes(&d, sizeof d);
    }
    return f.h;
  }
  std::size_t tiles() const { return tile_digest_.size(); }
  /// 0 if no full S_comb has arrived.
  std::uint64_t scombDigest() const {
    if (!scomb_complete_) return 0;
    Fnv f;
    f.vec(scomb_);
    return f.h;
  }

 private:
  struct Seen {
    std::int64_t stamp_ns = 0;
    std::int64_t arrival_ns = 0;
  };
  Bus bus_;
  Publisher<ObservationMsg> obs_;
  Publisher<PoseMsg> pose_;
  Publisher<PatchEmbeddingsMsg> patches_;
  Publisher<QuerySetMsg> qset_;
  Subscription<MapWindowMsg> combined_;
  Subscription<CandidatesMsg> candidates_;
  Subscription<MapTileMsg> tiles_;
  std::unique_ptr<bridge::BridgeSet> bridges_;
  std::optional<dds::HealthMonitor> health_;
  std::vector<float> scomb_;
  bool scomb_complete_ = false;
  std::map<int, std::uint64_t> tile_digest_;
  std::vector<std::int64_t> sent_at_, back_at_, stamp_;
  std::uint64_t restamped_ = 0;
  std::map<std::string, Seen> health_seen_;
  std::int64_t last_output_ns_ = 0;
};

// ---- one scenario run -----------------------------------------------------------------------

/// The fault-free run's final digests, which every scenario compares with.
struct Reference {
  std::uint64_t map = 0;
  std::uint64_t scomb = 0;
  std::size_t tiles = 0;
};

struct RunContext {
  const Scenario& scenario;
  const FaultRunOptions& options;
  const Reference* reference;  ///< null for the baseline itself
  fs::path dir;
  bool isolated = false;  ///< In its own network / mount namespaces.
};

std::string flowYaml(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

LatencyBenchConfig workloadConfig(const FaultRunOptions& o) {
  LatencyBenchConfig c;
  c.rate_hz = 1000.0 / o.period_ms;
  return c;
}

/// The default layout's update checkpoint folder in a scenario's folder.
fs::path defaultCheckpointDir(const fs::path& dir) { return dir / "ckpt" / "update-update.ckpt.d"; }

/// The processes of the layout under test: name -> stage YAMLs.
Expected<std::vector<std::pair<std::string, std::vector<std::string>>>> layoutProcesses(
    const FaultRunOptions& o, const fs::path& dir) {
  const LatencyBenchConfig c = workloadConfig(o);
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  if (!o.layout_file.empty()) {
    auto p = benchLayoutFileProcesses(c, o.layout_file, dir);
    if (!p) return p.status();
    out = *p;
  } else {
    for (const char* s : kCoreStageTypes) {
      YAML::Node n(YAML::NodeType::Map);
      n["type"] = s;
      n["period_ms"] = o.period_ms;
      n["release"] = "input";
      YAML::Node map(YAML::NodeType::Map);
      map["preset"] = "sim";
      map["size_x"] = c.map_size;
      map["size_y"] = c.map_size;
      map["feature_dim"] = c.feature_dim;
      n["map"] = map;
      if (std::string(s) == "update") {
        n["checkpoint_path"] = defaultCheckpointDir(dir).string();
        n["checkpoint_every"] = 1;
      }
      if (std::string(s) == "query") n["full_refresh_ticks"] = 8;
      out.emplace_back(s, std::vector<std::string>{flowYaml(n)});
    }
  }
  return out;
}

/// The process that runs `stage` (the first whose stage list names it).
std::string processOf(const std::vector<std::pair<std::string, std::vector<std::string>>>& procs,
                      const std::string& stage) {
  for (const auto& [name, stages] : procs) {
    for (const auto& s : stages) {
      if (s.find("type: " + stage) != std::string::npos) return name;
    }
  }
  return "";
}

/// `bridge`: process name -> its own `bridge:` map (flow YAML), e.g. the test fault shim.
void writeLayout(const fs::path& path, const std::string& name, int domain,
                 const std::string& cyclone,
                 const std::vector<std::pair<std::string, std::vector<std::string>>>& procs,
                 const std::map<std::string, std::string>& bridge = {}) {
  std::ofstream out(path);
  out << "name: " << name << "\nrestart_limit: 3\nstop_timeout_ms: 5000\n"
      << "dds: {domain: " << domain << ", config: " << cyclone << "}\nprocesses:\n";
  for (const auto& [pname, stages] : procs) {
    out << "  - name: " << pname << "\n    health_period_ms: " << kHealthPeriodMs << "\n";
    if (auto it = bridge.find(pname); it != bridge.end()) {
      out << "    bridge: " << it->second << "\n";
    }
    out << "    stages:\n";
    for (const auto& s : stages) out << "      - " << s << "\n";
  }
}

/// The Cyclone config of one side of a partition: `iface`, peers both sides.
std::string vethCyclone(const std::string& loopback_xml, const std::string& iface) {
  std::string x = loopback_xml;
  auto rep = [&](const std::string& from, const std::string& to) {
    const auto at = x.find(from);
    if (at != std::string::npos) x.replace(at, from.size(), to);
  };
  rep("<NetworkInterface name=\"lo\"/>", "<NetworkInterface name=\"" + iface + "\"/>");
  rep("<Peer address=\"127.0.0.1\"/>",
      "<Peer address=\"10.213.0.1\"/><Peer address=\"10.213.0.2\"/>");
  return x;
}

FaultScenarioResult runOne(const RunContext& ctx, Reference* reference_out) {
  const Scenario& sc = ctx.scenario;
  const FaultRunOptions& o = ctx.options;
  FaultScenarioResult r;
  r.scenario = sc.info.name;
  r.family = sc.info.family;
  r.description = sc.info.description;
  r.period_ms = o.period_ms;
  const bool needs_isolation = sc.kind == Kind::kLoss || sc.kind == Kind::kPartition ||
                               sc.kind == Kind::kDiskReadOnly ||
                               sc.kind == Kind::kDiskReadOnlyAtStart || sc.kind == Kind::kDiskFull;
  if (needs_isolation && !ctx.isolated) {
    r.skipped = "needs its own network and mount namespaces (root)";
    return r;
  }
  if (sc.kind == Kind::kLoss && !haveTool("nft")) {
    r.skipped = "nft not found (apt install nftables)";
    return r;
  }
  if (sc.kind == Kind::kPartition && !haveTool("ip")) {
    r.skipped = "ip not found (apt install iproute2)";
    return r;
  }
  std::random_device rd;
  const std::string tag = "divnav-faults-" + std::to_string(getpid()) + "-" + std::to_string(rd());
  const int domain = 1 + static_cast<int>((static_cast<unsigned>(getpid()) + rd()) % 200);
  setenv("DIVNAV_DDS_TAG", tag.c_str(), 1);
  const fs::path dir = ctx.dir;
  fs::create_directories(dir / "ckpt");
  const std::string loopback_xml = readTextFile(o.cyclone_config);
  if (loopback_xml.empty()) {
    r.skipped = "cannot read the Cyclone config " + o.cyclone_config;
    return r;
  }
  auto procs = layoutProcesses(o, dir);
  if (!procs) {
    r.skipped = procs.status().toString();
    return r;
  }
  const std::string target = sc.stage.empty() ? "" : processOf(*procs, sc.stage);
  if (!sc.stage.empty() && target.empty()) {
    r.skipped = "the layout has no " + sc.stage + " stage";
    return r;
  }

  // Disk faults: the checkpoint folder is prepared before anything starts.
  if (sc.kind == Kind::kDiskReadOnly) {
    const std::string ck = (dir / "ckpt").string();
    if (mount(ck.c_str(), ck.c_str(), nullptr, MS_BIND, nullptr) != 0) {
      r.skipped = "bind mount: " + std::string(std::strerror(errno));
      return r;
    }
  } else if (sc.kind == Kind::kDiskReadOnlyAtStart) {
    // Read-only before the update stage starts: it cannot even make its checkpoint folder.
    const std::string ck = (dir / "ckpt").string();
    if (mount(ck.c_str(), ck.c_str(), nullptr, MS_BIND, nullptr) != 0 ||
        mount(nullptr, ck.c_str(), nullptr, MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr) != 0) {
      r.skipped = "read-only bind mount: " + std::string(std::strerror(errno));
      return r;
    }
  } else if (sc.kind == Kind::kDiskFull) {
    const std::string ck = (dir / "ckpt").string();
    if (mount("tmpfs", ck.c_str(), "tmpfs", 0, "size=64k") != 0) {
      r.skipped = "tmpfs mount: " + std::string(std::strerror(errno));
      return r;
    }
  }

  // Partition: the offboard processes in a second namespace behind a veth pair.
  const std::string offns = "dnf" + std::to_string(getpid());
  std::vector<std::pair<std::string, std::vector<std::string>>> robot_procs, off_procs;
  std::string driver_xml = loopback_xml;
  std::unique_ptr<NetnsLink> netns_link;
  if (sc.kind == Kind::kPartition) {
    for (const auto& p : *procs) {
      (p.first == processOf(*procs, "integrate") ? robot_procs : off_procs).push_back(p);
    }
    NetnsLinkSpec spec;
    spec.ns_b = offns;
    spec.if_a = "dnr0";
    spec.if_b = "dno0";
    spec.addr_a = "10.213.0.1";
    spec.addr_b = "10.213.0.2";
    auto link = NetnsLink::create(spec);
    if (!link) {
      r.skipped = link.status().toString();
      return r;
    }
    netns_link = std::move(*link);
    driver_xml = vethCyclone(loopback_xml, "dnr0");
    std::ofstream(dir / "robot.xml") << driver_xml;
    std::ofstream(dir / "offboard.xml") << vethCyclone(loopback_xml, "dno0");
    writeLayout(dir / "robot.yaml", "faults-robot", domain, (dir / "robot.xml").string(),
                robot_procs);
    writeLayout(dir / "offboard.yaml", "faults-offboard", domain, (dir / "offboard.xml").string(),
                off_procs);
  } else {
    std::map<std::string, std::string> bridge;
    if (sc.kind == Kind::kShimDelay || sc.kind == Kind::kShimReorder) {
      const std::string p = processOf(*procs, sc.stage);
      if (p.empty()) {
        r.skipped = "the layout has no " + sc.stage + " stage";
        return r;
      }
      bridge[p] = sc.kind == Kind::kShimDelay
                      ? "{test_send_fault: {topic: cell_measurements, delay_ms: " +
                            std::to_string(static_cast<int>(2 * o.period_ms)) + "}}"
                      : std::string(
                            "{test_send_fault: {topic: cell_measurements, "
                            "reorder_every: 4}}");
    }
    writeLayout(dir / "layout.yaml", "faults", domain, o.cyclone_config, *procs, bridge);
  }

  auto dom = dds::Domain::create(domain, driver_xml);
  if (!dom) {
    r.skipped = dom.status().toString();
    return r;
  }
  auto participant = dds::Participant::create(domain);
  if (!participant) {
    r.skipped = participant.status().toString();
    return r;
  }
  const bool burst = sc.kind == Kind::kRate;
  const int burst_frames = burst ? static_cast<int>(o.stall_s * 1000.0 / o.period_ms * 10.0) : 0;
  const int extra_frames = sc.kind == Kind::kSensor ? 16 : 0;
  const int max_frames = o.frames + burst_frames + extra_frames + 4;
  Driver driver;
  if (Status s = driver.connect(*participant, max_frames); !s) {
    r.skipped = s.toString();
    return r;
  }
  Launch launch, launch_off;
  if (sc.kind == Kind::kPartition) {
    if (Status s = launch.start({}, (dir / "robot.yaml").string(), (dir / "launch.log").string());
        !s) {
      r.skipped = s.toString();
      return r;
    }
    if (Status s = launch_off.start(netns_link->execPrefix(true), (dir / "offboard.yaml").string(),
                                    (dir / "launch-offboard.log").string());
        !s) {
      r.skipped = s.toString();
      return r;
    }
  } else if (Status s =
                 launch.start({}, (dir / "layout.yaml").string(), (dir / "launch.log").string());
             !s) {
    r.skipped = s.toString();
    return r;
  }
  Launch& target_launch = (sc.kind == Kind::kPartition && target != processOf(*procs, "integrate"))
                              ? launch_off
                              : launch;
  auto pidsOfAll = [&] {
    std::vector<pid_t> v = launch.pids();
    for (pid_t p : launch_off.pids()) v.push_back(p);
    return v;
  };

  // Discovery: the driver's topics matched and every stage's health seen.
  const std::int64_t start_deadline = nowNs() + 30'000'000'000;
  auto everyStageHealthy = [&] {
    for (const char* s : kCoreStageTypes) {
      if (driver.healthArrival(s) == 0) return false;
    }
    return true;
  };
  std::optional<Cgroup> cgroup;
  while (nowNs() < start_deadline && !(driver.matched() && everyStageHealthy())) {
    // The memory fault's process joins its cgroup as soon as it is started, so what it allocates
    // is charged there (charges do not move with a process on these kernels).
    if (sc.kind == Kind::kMemory && !cgroup && target_launch.pidOf(target) > 0) {
      auto cg = Cgroup::create("memory", tag);
      if (!cg || !cg->add(target_launch.pidOf(target))) {
        r.skipped = "cannot make a memory cgroup";
        return r;
      }
      cgroup.emplace(std::move(*cg));
    }
    driver.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!(driver.matched() && everyStageHealthy())) {
    // The system under test failing to start under the fault is a failure, not a skip.
    r.ran = true;
    r.failed.push_back(std::string(kNotUp) + " within 30 s (see " + (dir / "launch.log").string() +
                       ")");
    return r;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  r.ran = true;

  const SyntheticStreamShape shape = workloadConfig(o).shape();
  driver.publishQuery(shape);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  const std::int64_t period_ns = static_cast<std::int64_t>(o.period_ms * 1e6);
  const std::int64_t stall_ns = static_cast<std::int64_t>(o.stall_s * 1e9);
  // Fault bookkeeping.
  std::int64_t t_fault = 0, t_end = 0, t_detect = 0;
  std::string detected_by;
  // The memory fault: when the kernel's OOM killer acted in the stage's cgroup (its oom_kill
  // count, polled every 5 ms), so detection counts from the failure, not from the limit.
  std::atomic<std::int64_t> t_oom{0};
  std::atomic<bool> oom_watch_stop{false};
  std::thread oom_watch;
  struct JoinOnExit {
    std::atomic<bool>& stop;
    std::thread& t;
    ~JoinOnExit() {
      stop.store(true);
      if (t.joinable()) t.join();
    }
  } oom_watch_join{oom_watch_stop, oom_watch};
  bool fault_on = false;
  std::uint64_t fault_seq = 0;  ///< Last frame sent before the fault.
  std::vector<double> rss_warm;
  auto noteDetect = [&](std::int64_t t, const std::string& by) {
    if (t > 0 && t >= t_fault && (t_detect == 0 || t < t_detect)) {
      t_detect = t;
      detected_by = by;
    }
  };
  std::map<std::string, std::uint64_t> deadline0, stale0;
  auto snapshotCounters = [&] {
    for (const char* s : kCoreStageTypes) {
      const auto h = driver.health(s);
      deadline0[s] = h.deadline_missed;
      stale0[s] = h.stale;
    }
  };

  std::uint64_t rejected_all0 = 0;
  auto rejectedAll = [&] {
    std::uint64_t n = 0;
    for (const auto& row : driver.healthRows()) n += row.health.rejected;
    return n;
  };
  auto inject = [&](std::uint64_t seq_now) {
    rejected_all0 = rejectedAll();
    fault_seq = seq_now;
    t_fault = nowNs();
    fault_on = true;
    snapshotCounters();
    const pid_t pid = target.empty() ? -1 : target_launch.pidOf(target);
    switch (sc.kind) {
      case Kind::kKill:
        ::kill(pid, SIGKILL);
        t_end = t_fault;
        fault_on = false;
        break;
      case Kind::kStop:
        ::kill(pid, SIGSTOP);
        break;
      case Kind::kLoss: {
        const std::string rule =
            "table inet divnav_faults { chain out { type filter hook output "
            "priority 0; oifname \"lo\" meta l4proto udp numgen random mod "
            "100 < " +
            std::to_string(static_cast<int>(sc.value)) + " counter drop; }; }";
        std::ofstream(dir / "loss.nft") << rule << "\n";
        if (Status s = tool({"nft", "-f", (dir / "loss.nft").string()}); !s) {
          r.failed.push_back("could not add the loss rule: " + s.toString());
        }
        break;
      }
      case Kind::kPartition:
        if (Status s = netns_link->setLinkUp(false); !s) {
          r.failed.push_back(s.toString());
        }
        break;
      case Kind::kCpu: {
        auto cg = Cgroup::create("cpu", tag);
        if (!cg) {
          r.failed.push_back(cg.status().toString());
          break;
        }
        cgroup.emplace(std::move(*cg));
        for (Status s : {cgroup->write("cpu.cfs_period_us", "100000"),
                         cgroup->write("cpu.cfs_quota_us", "10000"), cgroup->add(pid)}) {
          if (!s) r.failed.push_back(s.toString());
        }
        break;
      }
      case Kind::kDiskReadOnly: {
        // The folder turns read-only under the running stage (a file system remounted ro).
        const std::string ck = (dir / "ckpt").string();
        if (mount(nullptr, ck.c_str(), nullptr, MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr) != 0) {
          r.failed.push_back("remount read-only: " + std::string(std::strerror(errno)));
        }
        t_end = t_fault;
        fault_on = false;
        break;
      }
      case Kind::kDiskReadOnlyAtStart: {
        // The operator fixes the file system: the stage's retried writes now land.
        const std::string ck = (dir / "ckpt").string();
        if (mount(nullptr, ck.c_str(), nullptr, MS_BIND | MS_REMOUNT, nullptr) != 0) {
          r.failed.push_back("remount read-write: " + std::string(std::strerror(errno)));
        }
        t_end = t_fault;
        fault_on = false;
        break;
      }
      case Kind::kMemory: {
        if (!cgroup) {
          r.failed.push_back("no memory cgroup");
          break;
        }
        (void)cgroup->write("memory.swappiness", "0");
        // Step the limit down from what it uses until the kernel refuses (it cannot reclaim
        // more): the stage's next allocations then have no room and it is killed.
        const double rss = procSample(pid).rss_mib;
        long usage = std::atol(cgroup->read("memory.usage_in_bytes").c_str());
        long limit = usage;
        while (limit > (1L << 20) &&
               cgroup->write("memory.limit_in_bytes", std::to_string(limit))) {
          limit -= 64L << 10;
        }
        r.notes.push_back("memory limit stepped down to " + std::to_string((limit >> 20) + 1) +
                          " MiB from a charge of " + std::to_string(usage >> 20) + " MiB, RSS " +
                          std::to_string(static_cast<int>(rss)) + " MiB");
        const fs::path oom_file = cgroup->dir() / "memory.oom_control";
        oom_watch = std::thread([oom_file, &t_oom, &oom_watch_stop] {
          while (!oom_watch_stop.load()) {
            const std::string text = readTextFile(oom_file.string());
            const auto at = text.find("oom_kill ");
            if (at != std::string::npos && std::atol(text.c_str() + at + 9) > 0) {
              t_oom.store(nowNs());
              return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
        });
        break;
      }
      default:  // a fault that is over once injected (or one that the stream itself carries)
        t_end = t_fault;
        fault_on = false;
        break;
    }
  };
  auto heal = [&] {
    const pid_t pid = target.empty() ? -1 : target_launch.pidOf(target);
    switch (sc.kind) {
      case Kind::kStop:
        ::kill(pid, SIGCONT);
        break;
      case Kind::kLoss:
        (void)tool({"nft", "delete", "table", "inet", "divnav_faults"});
        break;
      case Kind::kPartition:
        (void)netns_link->setLinkUp(true);
        break;
      case Kind::kCpu:
        cgroup.reset();
        break;
      default:
        break;
    }
    t_end = nowNs();
    fault_on = false;
  };
  // How long a timed fault lasts.
  std::int64_t fault_length_ns = 0;
  if (sc.kind == Kind::kStop) fault_length_ns = stall_ns;
  if (sc.kind == Kind::kPartition) fault_length_ns = static_cast<std::int64_t>(sc.value * 1e9);
  if (sc.kind == Kind::kLoss || sc.kind == Kind::kCpu) {
    fault_length_ns = period_ns * std::max(1, o.frames / 3);
  }

  // The stream: frames on the period grid; the fault after frame fault_frame.
  std::uint64_t seq = 0;
  int sent = 0;
  std::int64_t next = nowNs();
  const std::int64_t silence_ns =
      static_cast<std::int64_t>(kSilencePeriods * kHealthPeriodMs * 1e6);
  auto watch = [&] {
    driver.poll();
    const std::int64_t now = nowNs();
    if (t_fault == 0 || t_detect != 0) return;
    for (const char* s : kCoreStageTypes) {
      const std::int64_t last = driver.healthArrival(s);
      if (last > 0 && now - last > silence_ns) {
        noteDetect(std::max(t_fault, last + silence_ns), std::string("health silence (") + s + ")");
      }
    }
    if (sc.kind == Kind::kKill || sc.kind == Kind::kMemory) {
      const std::int64_t t = target_launch.lineTime("[launch] " + target + " died", t_fault);
      noteDetect(t, "supervisor");
      if (sc.kind == Kind::kMemory && t > 0 && fault_on) {  // the fault is over: it was killed
        t_end = t;
        fault_on = false;
      }
    }
    for (const char* s : kCoreStageTypes) {
      const auto h = driver.health(s);
      if (h.deadline_missed > deadline0[s]) noteDetect(now, std::string("deadline (") + s + ")");
      if (h.stale > stale0[s]) noteDetect(now, std::string("stale input (") + s + ")");
    }
    if (sc.kind == Kind::kSensor && rejectedAll() > rejected_all0) noteDetect(now, "rejected");
  };
  auto sleepUntil = [&](std::int64_t t) {
    while (nowNs() < t) {
      watch();
      if (fault_on && fault_length_ns > 0 && nowNs() >= t_fault + fault_length_ns) heal();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  };
  auto afterWarmup = [&] {
    rss_warm.clear();
    for (pid_t p : pidsOfAll()) rss_warm.push_back(procSample(p).rss_mib);
  };
  int good_k = 0;  // the stream's frame index (the same frames as the baseline)
  const std::vector<Driver::Mutation> bad_frames = {
      // Frames with an error first (rejected), then fully invalid depth (accepted, empty).
      [](auto& ob, auto&, auto&) {  // intrinsics of a 4x larger image: centre outside
        const CameraIntrinsics big =
            CameraIntrinsics::fromHorizontalFov(ob.width_px * 4, ob.height_px * 4, 90.0);
        ob.intrinsics.fx_px = big.fx_px;
        ob.intrinsics.fy_px = big.fy_px;
        ob.intrinsics.cx_px = big.cx_px;
        ob.intrinsics.cy_px = big.cy_px;
      },
      [](auto&, auto& pe, auto&) { pe.data[3] = std::numeric_limits<float>::quiet_NaN(); },
      [](auto&, auto& pe, auto&) { std::fill(pe.data.begin(), pe.data.end(), 0.0f); },
      [](auto& ob, auto&, auto& po) {  // not orthonormal
        ob.T_W_C(0, 0) *= 1.5;
        po.T_W_C = ob.T_W_C;
      },
      [](auto& ob, auto&, auto& po) {  // teleport: 50 m away
        ob.T_W_C(0, 3) += 50.0;
        po.T_W_C = ob.T_W_C;
      },
      [](auto& ob, auto&, auto&) {  // NaN in the pose
        ob.T_W_C(1, 3) = std::numeric_limits<double>::quiet_NaN();
      },
      [](auto& ob, auto&, auto&) {  // all NaN depth
        std::fill(ob.depth_m.begin(), ob.depth_m.end(), std::numeric_limits<float>::quiet_NaN());
      },
      [](auto& ob, auto&, auto&) {  // all +inf (no return)
        std::fill(ob.depth_m.begin(), ob.depth_m.end(), std::numeric_limits<float>::infinity());
      },
      [](auto& ob, auto&, auto&) { std::fill(ob.depth_m.begin(), ob.depth_m.end(), 0.0f); },
      [](auto& ob, auto&, auto&) { std::fill(ob.depth_m.begin(), ob.depth_m.end(), -1.0f); },
  };
  const std::int64_t clock_jump_ns = 30'000'000'000;
  while (good_k < o.frames) {
    sleepUntil(next);
    next += period_ns;
    if (sc.kind == Kind::kReorder && good_k == o.fault_frame + 1 && good_k + 1 < o.frames) {
      // Frames k+1 then k: the older one arrives after the newer.
      driver.publishFrame(shape, good_k + 1, seq + 2);
      driver.publishFrame(shape, good_k, seq + 1);
      seq += 2;
      good_k += 2;
      sent += 2;
      continue;
    }
    std::int64_t stamp_offset = 0;
    if (sc.kind == Kind::kClockJump && good_k > o.fault_frame && good_k <= o.fault_frame + 2) {
      stamp_offset = -clock_jump_ns;
    }
    if (sc.kind == Kind::kClockJump && good_k > o.fault_frame + 2 && good_k <= o.fault_frame + 4) {
      stamp_offset = clock_jump_ns;
    }
    driver.publishFrame(shape, good_k, ++seq, stamp_offset);
    ++sent;
    if (sc.kind == Kind::kDuplicate && good_k > o.fault_frame &&
        good_k <= o.fault_frame + std::max(1, o.frames / 3)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      driver.publishFrame(shape, good_k, seq);  // the same frame again, same seq
    }
    if (good_k == 2) afterWarmup();
    if (good_k == o.fault_frame) {
      if (sc.kind == Kind::kSensor) {
        // Bad frames between two good ones, each its own source frame, a period apart.
        bool first = true;
        for (const auto& bad : bad_frames) {
          sleepUntil(next);
          next += period_ns;
          if (first) inject(seq);  // detection counts from the first bad frame
          first = false;
          driver.publishFrame(shape, good_k, ++seq, 0, bad);
          ++sent;
        }
        t_end = nowNs();
        fault_on = false;
      } else if (sc.kind == Kind::kRate) {
        inject(seq);
        // 10x: this frame again, as new source frames, at a tenth of the period.
        const std::int64_t fast = period_ns / 10;
        std::int64_t t = nowNs();
        for (int i = 0; i < burst_frames; ++i) {
          t += fast;
          sleepUntil(t);
          driver.publishFrame(shape, good_k, ++seq);
          ++sent;
        }
        t_end = nowNs();
        fault_on = false;
        next = nowNs() + period_ns;
      } else if (sc.kind != Kind::kBaseline && sc.kind != Kind::kShimDelay &&
                 sc.kind != Kind::kShimReorder) {
        // (The shim faults are on for the whole run: no moment to detect or recover from.)
        inject(seq);
      }
    }
    ++good_k;
    if (o.progress) {
      std::fprintf(stderr, "\r  %-22s frame %d/%d ", sc.info.name.c_str(), good_k, o.frames);
      std::fflush(stderr);
    }
  }
  if (fault_on) heal();
  if (o.progress) std::fprintf(stderr, "\n");
  // The way out: the last frame's candidates, then quiet for a second (up to 20 s).
  const std::int64_t out_deadline = nowNs() + 20'000'000'000;
  while (nowNs() < out_deadline && driver.backAt(seq) == 0) sleepUntil(nowNs() + 20'000'000);
  while (nowNs() < out_deadline && nowNs() - driver.lastOutputNs() < 1'000'000'000) {
    sleepUntil(nowNs() + 20'000'000);
  }
  // Give health one more round.
  sleepUntil(nowNs() + static_cast<std::int64_t>(3 * kHealthPeriodMs * 1e6));

  // ---- figures
  r.frames_sent = sent;
  std::string lost_seqs;
  for (std::uint64_t s = 1; s <= seq; ++s) {
    if (driver.backAt(s) > 0) {
      ++r.frames_back;
    } else {
      lost_seqs += (lost_seqs.empty() ? "" : ",") + std::to_string(s);
    }
  }
  r.periods_lost = r.frames_sent - r.frames_back;
  if (!lost_seqs.empty()) r.notes.push_back("frames without candidates: " + lost_seqs);
  oom_watch_stop.store(true);
  if (oom_watch.joinable()) oom_watch.join();
  if (sc.kind == Kind::kMemory && t_oom.load() > 0 && t_fault > 0) {
    r.notes.push_back("OOM kill " + std::to_string(static_cast<int>(msSince(t_fault, t_oom))) +
                      " ms after the limit (at the stage's next allocation)");
    t_fault = t_oom.load();  // detection counts from the failure
  }
  if (t_fault > 0 && t_detect > 0) {
    // (max: the 5 ms OOM poll may see the kill after the supervisor did.)
    r.detection_ms = std::max(0.0, msSince(t_fault, t_detect));
    r.detected_by = detected_by;
  }
  if (t_end > 0) {
    for (std::uint64_t s = fault_seq + 1; s <= seq; ++s) {
      if (driver.sentAt(s) >= t_end && driver.backAt(s) > 0) {
        r.recovery_ms = msSince(t_end, driver.backAt(s));
        break;
      }
    }
  }
  for (const char* s : kCoreStageTypes) {
    const auto h = driver.health(s);
    r.samples_lost += h.lost + h.dropped;
    r.rejected += h.rejected;
    r.stale += h.stale;
  }
  for (pid_t p : pidsOfAll()) {
    r.peak_rss_mib = std::max(r.peak_rss_mib, procSample(p).peak_rss_mib);
  }
  if (!rss_warm.empty()) {
    double now_sum = 0, warm_sum = 0;
    for (pid_t p : pidsOfAll()) now_sum += procSample(p).rss_mib;
    for (double v : rss_warm) warm_sum += v;
    r.rss_growth_mib = now_sum - warm_sum;
  }
  const std::uint64_t map = driver.mapDigest();
  const std::uint64_t scomb = driver.scombDigest();
  if (reference_out) *reference_out = {map, scomb, driver.tiles()};
  if (ctx.reference && sc.kind != Kind::kRate) {
    r.map_equal = map == ctx.reference->map;
    r.scomb_equal = scomb != 0 && scomb == ctx.reference->scomb;
  }
  const int restarts =
      target.empty() ? 0 : target_launch.countLines("[launch] restarting " + target);
  if (!target.empty()) r.notes.push_back("restarts of " + target + ": " + std::to_string(restarts));
  r.restarts = restarts;
  r.notes.push_back("map tiles " + std::to_string(driver.tiles()));
  r.notes.push_back("stale inputs " + std::to_string(r.stale));
  if (driver.restamped() > 0) {
    r.failed.push_back(std::to_string(driver.restamped()) +
                       " candidates messages carried another stamp than their frame's");
  }
  if (sc.kind == Kind::kDiskReadOnly || sc.kind == Kind::kDiskReadOnlyAtStart ||
      sc.kind == Kind::kDiskFull) {
    r.reported = launch.countLines("[checkpoint]") + launch.countLines("checkpoint folder");
    r.notes.push_back("checkpoint error log lines " + std::to_string(r.reported));
  }
  for (const auto& row : driver.healthRows()) {
    if (row.stage.find(".bridge") != std::string::npos) {
      r.samples_lost += row.health.lost;
      r.rejected += row.health.rejected;
    }
  }

  // ---- clean up: the launcher stops its children; then nothing of this run may be left
  cgroup.reset();
  if (sc.kind == Kind::kMemory) {
    r.notes.push_back("OOM kills: " + std::to_string(target_launch.countLines("died of signal 9")));
  }
  const auto children = launch.processPids();
  (void)launch.stop();
  (void)launch_off.stop();
  int left = 0;
  for (const auto& [name, pid] : children) {
    if (pid > 0 && ::kill(pid, 0) == 0) {
      ++left;
      ::kill(pid, SIGKILL);
    }
  }
  if (left > 0) r.failed.push_back(std::to_string(left) + " stage process(es) outlived the run");
  // A sanitizer build's report from a stage (the launcher restarts a process that aborted, so
  // the figures alone might not show it).
  int reports = 0;
  for (const char* what : {"ERROR: AddressSanitizer", "ERROR: LeakSanitizer",
                           "runtime error:", "WARNING: ThreadSanitizer"}) {
    reports += launch.countLines(what) + launch_off.countLines(what);
  }
  if (reports > 0) {
    r.failed.push_back(std::to_string(reports) + " sanitizer report line(s) from the stages (see " +
                       (dir / "launch.log").string() + ")");
  }
  if (sc.kind == Kind::kDiskReadOnlyAtStart && o.layout_file.empty()) {
    // Stopped: the final checkpoint is committed once the folder could be made.
    const fs::path ck = defaultCheckpointDir(dir);
    if (!CheckpointStore::exists(ck.string())) {
      r.failed.push_back("no checkpoint in " + ck.string() + " after the file system was fixed");
    }
  }
  return r;
}

/// The verdict: bounds (x scale on a loaded machine) and the data checks of each family.
void judge(FaultScenarioResult& r, const Scenario& sc, const FaultRunOptions& o, double scale) {
  if (!r.ran) return;
  if (!r.failed.empty() && r.failed.front().starts_with(kNotUp)) return;  // nothing to judge
  const double detect_bound_ms = 1000.0 * scale;
  const double recover_bound_ms = 3.0 * o.period_ms * scale;
  // A killed process's recovery also holds its restart, which takes wall-clock time whatever the
  // period: spawn, DDS participant, discovery of its peers, the durable history's replay
  // (0.6-1.0 s measured on the idle 2-core machine). The suite's short 250 ms period must not
  // turn that into a tighter bound than the real 625 ms one.
  constexpr double kRestartAllowanceMs = 1000.0;
  const double restart_bound_ms = (kRestartAllowanceMs + 3.0 * o.period_ms) * scale;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) r.failed.push_back(what);
  };
  auto detectWithin = [&](double bound) {
    need(r.detection_ms >= 0 && r.detection_ms <= bound,
         "detection " +
             (r.detection_ms < 0 ? std::string("never") : std::to_string(r.detection_ms) + " ms") +
             " > " + std::to_string(static_cast<int>(bound)) + " ms");
  };
  auto recoverWithin = [&](double bound) {
    need(r.recovery_ms >= 0 && r.recovery_ms <= bound,
         "recovery " +
             (r.recovery_ms < 0 ? std::string("never") : std::to_string(r.recovery_ms) + " ms") +
             " > " + std::to_string(static_cast<int>(bound)) + " ms");
  };
  const bool map_ok = r.map_equal.value_or(false);
  const bool scomb_ok = r.scomb_equal.value_or(false);
  const int outage_frames = static_cast<int>(std::ceil(3.0 * scale)) + 1;
  // The stateless integrate stage may lose the frames of its outage (at most `bound`); the
  // stateful ones must end with the fault-free map and S_comb.
  auto lostAtMostOrEqual = [&](int bound, const char* outage) {
    if (sc.stage == "integrate") {
      need(r.periods_lost <= bound, "more frames lost (" + std::to_string(r.periods_lost) +
                                        ") than " + outage + " (" + std::to_string(bound) + ")");
    } else {
      need(map_ok, "final map differs from the fault-free run");
      need(scomb_ok, "final S_comb differs from the fault-free run");
    }
  };
  switch (sc.kind) {
    case Kind::kBaseline:
      need(r.periods_lost == 0, "the fault-free run lost frames");
      break;
    case Kind::kKill:
    case Kind::kMemory:
      // A memory limit kills the stage only when it next needs memory: its detection counts
      // from the OOM kill (the wait before it is a note).
      detectWithin(detect_bound_ms);
      recoverWithin(restart_bound_ms);
      lostAtMostOrEqual(outage_frames, "were in flight");
      break;
    case Kind::kStop:
      detectWithin(2.0 * o.period_ms * scale);
      recoverWithin(recover_bound_ms);
      // integrate's camera frames of the stall are gone (latest value)
      lostAtMostOrEqual(static_cast<int>(std::ceil(o.stall_s * 1000.0 / o.period_ms)) + 2,
                        "the stall held");
      break;
    case Kind::kLoss:
    case Kind::kPartition:
      recoverWithin(recover_bound_ms * (sc.kind == Kind::kPartition ? 2.0 : 1.0));
      if (r.periods_lost == 0) {
        need(map_ok, "no frame counted lost, yet the map differs");
        need(scomb_ok, "no frame counted lost, yet S_comb differs");
      }
      if (sc.kind == Kind::kLoss && sc.value <= 20.0) {
        need(r.frames_back * 10 >= r.frames_sent * 9,
             "rate not held: " + std::to_string(r.frames_back) + " of " +
                 std::to_string(r.frames_sent) + " frames came back");
      }
      break;
    case Kind::kSensor:
      detectWithin(detect_bound_ms);
      need(r.rejected >= 6, "fewer bad frames rejected (" + std::to_string(r.rejected) +
                                ") than sent with errors (6)");
      need(map_ok, "bad frames changed the map");
      need(scomb_ok, "bad frames changed S_comb");
      break;
    case Kind::kDuplicate:
    case Kind::kClockJump:
      need(map_ok, "the map differs from the fault-free run");
      need(scomb_ok, "S_comb differs from the fault-free run");
      if (sc.kind == Kind::kClockJump) need(r.stale > 0, "the jumped stamps were not counted");
      break;
    case Kind::kShimDelay:
      // Late, not lost: every frame comes back and the map is the fault-free one.
      need(r.frames_back == r.frames_sent,
           "frames lost to a delay: " + std::to_string(r.frames_sent - r.frames_back));
      need(map_ok, "the map differs from the fault-free run");
      need(scomb_ok, "S_comb differs from the fault-free run");
      need(r.restarts == 0, "the integrate process was restarted");
      need(r.stale > 0, "the late inputs were not counted as stale");
      break;
    case Kind::kShimReorder: {
      // A frame written after a newer one is fused late by update (counted stale); its own
      // candidates never come (the graph has moved on): at most every 4th frame.
      const int reordered = (r.frames_sent + 3) / 4;
      need(r.frames_back >= r.frames_sent - reordered,
           "more frames lost (" + std::to_string(r.periods_lost) + ") than were reordered (" +
               std::to_string(reordered) + ")");
      need(r.stale + r.samples_lost >= static_cast<std::uint64_t>(r.periods_lost),
           "a late frame was not counted (stale + lost < frames lost)");
      need(r.restarts == 0, "the integrate process was restarted");
      break;
    }
    case Kind::kReorder:
      // Sent back to back: the older frame replaces the newer one in the integrate process's
      // keep-last-1 sensor reader (newest arrival wins, no counter sees it), or both are
      // integrated and the older one is fused late (stale); either way one frame is lost
      // (docs/faults.md) and the rest of the stream goes on.
      need(r.frames_back >= r.frames_sent - 1, "more than the late frame was lost");
      break;
    case Kind::kRate:
    case Kind::kCpu:
      recoverWithin(recover_bound_ms * 2.0);
      need(r.rss_growth_mib < 64.0, "RSS grew " + std::to_string(r.rss_growth_mib) + " MiB");
      break;
    case Kind::kDiskReadOnly:
    case Kind::kDiskReadOnlyAtStart:
    case Kind::kDiskFull:
      need(map_ok, "the map differs from the fault-free run");
      need(scomb_ok, "S_comb differs from the fault-free run");
      need(r.restarts == 0, "the update stage was restarted " + std::to_string(r.restarts) +
                                " time(s): it must keep running");
      need(r.reported > 0, "the checkpoint failure was not reported in the log");
      break;
  }
}

/// Runs `sc` in a forked child (isolated if it can be), the result back through a JSON file.
FaultScenarioResult runForked(const Scenario& sc, const FaultRunOptions& o, const fs::path& root,
                              const Reference* reference, Reference* reference_out) {
  const fs::path dir = root / sc.info.name;
  fs::create_directories(dir);
  const fs::path result_file = dir / "result.json";
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    spdlog::set_level(spdlog::level::warn);  // the driver's bridge lines are noise here
    const Status iso = isolate();
    RunContext ctx{sc, o, reference, dir, static_cast<bool>(iso)};
    Reference ref;
    FaultScenarioResult r = runOne(ctx, &ref);
    if (!iso && r.skipped.empty() && !r.ran) r.skipped = iso.toString();
    nlohmann::json j = faultResultsToJson({r}, o)["scenarios"][0];
    j["_netns"] = netnsInode(0);
    j["_ref"] = {ref.map, ref.scomb, ref.tiles};
    j["_isolated"] = static_cast<bool>(iso);
    std::ofstream(result_file) << j.dump(1);
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(0);
  }
  FaultScenarioResult r;
  r.scenario = sc.info.name;
  r.family = sc.info.family;
  r.description = sc.info.description;
  if (pid < 0) {
    r.skipped = "fork failed";
    return r;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string text = readTextFile(result_file.string());
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    r.ran = true;
    r.failed.push_back("the scenario runner died (status " + std::to_string(status) +
                       ") without a result");
    return r;
  }
  r.ran = j.value("ran", false);
  r.skipped = j.value("skipped", std::string());
  r.period_ms = j.value("period_ms", 0.0);
  r.detection_ms = j.value("detection_ms", -1.0);
  r.detected_by = j.value("detected_by", std::string());
  r.recovery_ms = j.value("recovery_ms", -1.0);
  r.frames_sent = j.value("frames_sent", 0);
  r.frames_back = j.value("frames_back", 0);
  r.periods_lost = j.value("periods_lost", 0);
  r.samples_lost = j.value("samples_lost", std::uint64_t{0});
  r.rejected = j.value("rejected", std::uint64_t{0});
  r.stale = j.value("stale", std::uint64_t{0});
  if (j.contains("map_equal") && j["map_equal"].is_boolean())
    r.map_equal = j["map_equal"].get<bool>();
  if (j.contains("scomb_equal") && j["scomb_equal"].is_boolean()) {
    r.scomb_equal = j["scomb_equal"].get<bool>();
  }
  r.peak_rss_mib = j.value("peak_rss_mib", 0.0);
  r.rss_growth_mib = j.value("rss_growth_mib", 0.0);
  r.restarts = j.value("restarts", 0);
  r.reported = j.value("reported", 0);
  r.failed = j.value("failed", std::vector<std::string>());
  r.notes = j.value("notes", std::vector<std::string>());
  if (reference_out && j.contains("_ref")) {
    reference_out->map = j["_ref"][0].get<std::uint64_t>();
    reference_out->scomb = j["_ref"][1].get<std::uint64_t>();
    reference_out->tiles = j["_ref"][2].get<std::size_t>();
  }
  // Nothing of the run may be left: no named namespace, no cgroup, no process in its namespace.
  std::vector<std::string> leftovers;
  const std::string netns_file = "/run/netns/dnf" + std::to_string(pid);
  if (fs::exists(netns_file)) {
    leftovers.push_back(netns_file);
    (void)runTool({"ip", "netns", "del", "dnf" + std::to_string(pid)});
  }
  for (const char* controller : {"cpu", "memory"}) {
    std::error_code ec;
    const fs::path base = fs::path("/sys/fs/cgroup") / controller;
    for (const auto& e : fs::directory_iterator(base, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("divnav-faults-" + std::to_string(pid) + "-", 0) == 0) {
        leftovers.push_back(e.path().string());
        rmdir(e.path().c_str());
      }
    }
  }
  for (const auto& l : leftovers) r.failed.push_back("left behind: " + l);
  // No process in its network namespace.
  if (j.value("_isolated", false)) {
    const std::uint64_t ns = j.value("_netns", std::uint64_t{0});
    std::vector<pid_t> left;
    for (int i = 0; i < 50; ++i) {
      left = processesInNetns(ns, pid);
      if (left.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!left.empty()) {
      for (pid_t p : left) ::kill(p, SIGKILL);
      r.failed.push_back(std::to_string(left.size()) + " process(es) left in the namespace");
    }
  }
  return r;
}

std::string fmtMs(double ms) {
  if (ms < 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.0f", ms);
  return b;
}
std::string fmtEq(const std::optional<bool>& v) {
  if (!v) return "-";
  return *v ? "yes" : "no";
}

}  // namespace

std::vector<FaultScenarioInfo> faultScenarios() {
  std::vector<FaultScenarioInfo> out;
  for (const auto& s : coreScenarios()) out.push_back(s.info);
  for (const auto& s : lvlmFaultScenarios()) out.push_back(s);
  return out;
}

Expected<std::vector<FaultScenarioResult>> runFaultScenarios(const std::vector<std::string>& names,
                                                             const FaultRunOptions& options) {
  const auto core = coreScenarios();
  const auto lvlm = lvlmFaultScenarios();
  std::vector<const Scenario*> picked_core;
  std::vector<std::string> picked_lvlm;
  for (const std::string& n : names) {
    bool found = false;
    for (const auto& s : core) {
      if (n == "all" || n == s.info.name || n == s.info.family) {
        if (std::find(picked_core.begin(), picked_core.end(), &s) == picked_core.end()) {
          picked_core.push_back(&s);
        }
        found = true;
      }
    }
    for (const auto& s : lvlm) {
      if (n == "all" || n == s.name || n == s.family) {
        if (std::find(picked_lvlm.begin(), picked_lvlm.end(), s.name) == picked_lvlm.end()) {
          picked_lvlm.push_back(s.name);
        }
        found = true;
      }
    }
    if (!found) {
      return Status(ErrorCode::kInvalidArgument,
                    "faults: no scenario or family '" + n + "' (see `divnav faults list`)");
    }
  }
  if (!(options.period_ms >= 20.0) || options.frames < 8 || options.fault_frame < 3 ||
      options.fault_frame + 4 > options.frames || !(options.stall_s > 0.0)) {
    return Status(ErrorCode::kInvalidArgument,
                  "faults: need period >= 20 ms, frames >= 8, 3 <= fault frame <= frames - 4, "
                  "stall > 0");
  }
  FaultRunOptions o = options;
  if (o.cyclone_config.empty()) o.cyclone_config = DIVNAV_DEFAULT_DDS_CONFIG;
  // Every run streams the same frames (the baseline's): long enough that the longest timed fault
  // picked ends with six frames still to come.
  double longest_s = 0.0;
  for (const Scenario* sc : picked_core) {
    if (sc->kind == Kind::kStop || sc->kind == Kind::kRate)
      longest_s = std::max(longest_s, o.stall_s);
    if (sc->kind == Kind::kPartition) longest_s = std::max(longest_s, sc->value);
  }
  const int needed =
      o.fault_frame + static_cast<int>(std::ceil(longest_s * 1000.0 / o.period_ms)) + 6;
  if (needed > o.frames) {
    if (o.progress) {
      std::fprintf(stderr, "faults: %d frames per run (the longest fault needs them)\n", needed);
    }
    o.frames = needed;
  }
  std::random_device rd;
  const fs::path root =
      o.work_dir.empty()
          ? fs::temp_directory_path() /
                ("divnav-faults-" + std::to_string(getpid()) + "-" + std::to_string(rd() % 100000))
          : fs::path(o.work_dir);
  fs::create_directories(root);
  std::vector<FaultScenarioResult> results;
  const double scale = o.bound_scale;
  if (!picked_core.empty()) {
    Scenario base{{"baseline", "baseline", "the same stream with no fault (the reference)"},
                  Kind::kBaseline,
                  "",
                  0.0};
    Reference ref;
    FaultScenarioResult b = runForked(base, o, root, nullptr, &ref);
    judge(b, base, o, scale);
    results.push_back(b);
    for (const Scenario* s : picked_core) {
      FaultScenarioResult r = runForked(*s, o, root, b.pass() ? &ref : nullptr, nullptr);
      judge(r, *s, o, scale);
      if (!b.pass() && r.ran) r.failed.push_back("no fault-free reference (the baseline failed)");
      results.push_back(r);
      if (o.progress) {
        std::fprintf(stderr, "  %s: %s\n", r.scenario.c_str(),
                     r.ran ? (r.pass() ? "pass" : "FAIL") : ("skipped: " + r.skipped).c_str());
      }
    }
  }
  for (const std::string& n : picked_lvlm) results.push_back(runLvlmFaultScenario(n, o));
  if (!o.keep_files) {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  return results;
}

std::string formatFaultTable(const std::vector<FaultScenarioResult>& results) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "%-22s %9s %-20s %9s %6s %6s %6s %5s %5s %s\n", "scenario",
                "detect ms", "detected by", "recover", "lost", "samp.", "rej.", "map", "Scomb",
                "verdict");
  out << line;
  for (const auto& r : results) {
    std::string verdict = !r.ran ? "skipped (" + r.skipped + ")" : r.pass() ? "pass" : "FAIL";
    std::snprintf(line, sizeof line, "%-22s %9s %-20s %9s %6d %6llu %6llu %5s %5s %s\n",
                  r.scenario.c_str(), fmtMs(r.detection_ms).c_str(),
                  r.detected_by.empty() ? "-" : r.detected_by.c_str(), fmtMs(r.recovery_ms).c_str(),
                  r.periods_lost, static_cast<unsigned long long>(r.samples_lost),
                  static_cast<unsigned long long>(r.rejected), fmtEq(r.map_equal).c_str(),
                  fmtEq(r.scomb_equal).c_str(), verdict.c_str());
    out << line;
    for (const auto& f : r.failed) out << "    failed: " << f << "\n";
  }
  return out.str();
}

nlohmann::json faultResultsToJson(const std::vector<FaultScenarioResult>& results,
                                  const FaultRunOptions& options) {
  nlohmann::json j;
  j["simulation"] = "synthetic frames (SIMULATION) through the real stage processes over DDS";
  j["period_ms"] = options.period_ms;
  j["frames"] = options.frames;
  j["fault_frame"] = options.fault_frame;
  j["stall_s"] = options.stall_s;
  j["bound_scale"] = options.bound_scale;
  j["layout"] = options.layout_file.empty() ? std::string("per-stage") : options.layout_file;
  j["scenarios"] = nlohmann::json::array();
  for (const auto& r : results) {
    nlohmann::json s;
    s["scenario"] = r.scenario;
    s["family"] = r.family;
    s["description"] = r.description;
    s["ran"] = r.ran;
    s["skipped"] = r.skipped;
    s["period_ms"] = r.period_ms;
    s["detection_ms"] = r.detection_ms;
    s["detected_by"] = r.detected_by;
    s["recovery_ms"] = r.recovery_ms;
    s["frames_sent"] = r.frames_sent;
    s["frames_back"] = r.frames_back;
    s["periods_lost"] = r.periods_lost;
    s["samples_lost"] = r.samples_lost;
    s["rejected"] = r.rejected;
    s["stale"] = r.stale;
    s["map_equal"] = r.map_equal ? nlohmann::json(*r.map_equal) : nlohmann::json();
    s["scomb_equal"] = r.scomb_equal ? nlohmann::json(*r.scomb_equal) : nlohmann::json();
    s["peak_rss_mib"] = r.peak_rss_mib;
    s["rss_growth_mib"] = r.rss_growth_mib;
    s["restarts"] = r.restarts;
    s["reported"] = r.reported;
    s["failed"] = r.failed;
    s["notes"] = r.notes;
    s["pass"] = r.pass();
    j["scenarios"].push_back(s);
  }
  return j;
}

}  // namespace divnav::cli
