#include "divnav/host/launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>
#include <vector>

#include "divnav/dds/health_monitor.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/runtime/shutdown.hpp"

extern char** environ;

namespace divnav::host {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct ChildProc {
  std::string name;
  std::string config_path;
  pid_t pid = -1;
  int out_fd = -1;
  std::string partial;  ///< Output after the last newline.
  int restarts = 0;
  bool done = false;  ///< Exited for good (clean exit or restart limit reached).
  int last_status = 0;
};

Status bad(const std::string& what) { return Status(ErrorCode::kInvalidArgument, what); }

bool isLocalHost(const std::string& host) {
  if (host.empty() || host == "localhost" || host == "127.0.0.1") return true;
  char name[256] = {};
  return gethostname(name, sizeof(name) - 1) == 0 && host == name;
}

Status spawnChild(ChildProc& c, const std::string& exe) {
  int fds[2];
  if (pipe(fds) != 0) return Status(ErrorCode::kIo, "pipe: " + std::string(strerror(errno)));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  std::vector<std::string> args = {exe, "process", "--config", c.config_path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return Status(ErrorCode::kIo, "cannot start " + exe + ": " + strerror(rc));
  }
  fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  spdlog::info("[launch] started {} (pid {})", c.name, pid);
  return Status::ok();
}

/// Reads what is available and prints complete lines with the prefix. Returns false at EOF.
bool forward(ChildProc& c) {
  char buf[4096];
  for (;;) {
    const ssize_t n = read(c.out_fd, buf, sizeof(buf));
    if (n > 0) {
      c.partial.append(buf, static_cast<std::size_t>(n));
      std::size_t pos;
      while ((pos = c.partial.find('\n')) != std::string::npos) {
        std::fprintf(stdout, "[%s] %s\n", c.name.c_str(), c.partial.substr(0, pos).c_str());
        c.partial.erase(0, pos + 1);
      }
      std::fflush(stdout);
      continue;
    }
    if (n == 0) {
      if (!c.partial.empty()) std::fprintf(stdout, "[%s] %s\n", c.name.c_str(), c.partial.c_str());
      c.partial.clear();
      close(c.out_fd);
      c.out_fd = -1;
      return false;
    }
    return true;  // EAGAIN
  }
}

/// The other hosts' processes of a layout, as their stages' health samples show them: up or
/// missing, and whether they run this build and the configuration this layout gives them.
class RemoteWatch {
 public:
  RemoteWatch(const std::vector<const Layout::Process*>& remote, const std::string& this_host,
              double skew_bound_ms)
      : this_host_(this_host),
        skew_bound_ns_(static_cast<std::int64_t>(skew_bound_ms * 1e6)),
        start_(Clock::now()) {
    for (const Layout::Process* p : remote) {
      procs_.push_back({p->name, p->host, configDigest(p->config)});
    }
    if (!procs_.empty()) {
      std::string names;
      for (const auto& p : procs_) names += (names.empty() ? "" : ", ") + p.name + "@" + p.host;
      spdlog::info("[launch] host '{}': waiting for the other hosts' processes: {}", this_host_,
                   names);
    }
  }

  void update(const dds::HealthMonitor& monitor) {
    const std::vector<divnav_msg_StageHealth> samples = monitor.samples();
    for (Proc& p : procs_) {
      // Clocks: stamps that cross hosts assume synchronised clocks (chrony, PTP).
      if (!p.skew_reported) {
        if (auto lag = monitor.clockLagNs(p.name, p.host);
            lag && std::llabs(*lag) > skew_bound_ns_) {
          p.skew_reported = true;
          spdlog::warn(
              "[launch] {}@{}'s clock is {:.1f} ms {} this host's (bound {:.0f} ms): are "
              "both hosts synchronised (chrony, PTP)?",
              p.name, p.host, std::llabs(*lag) / 1e6, *lag > 0 ? "behind" : "ahead of",
              skew_bound_ns_ / 1e6);
        }
      }
      for (const divnav_msg_StageHealth& m : samples) {
        if (p.name != m.process || p.host != m.host) continue;
        if (!p.up) {
          p.up = true;
          spdlog::info("[launch] {}@{} is up (version {}, stage {})", p.name, p.host, m.version,
                       m.stage);
          if (std::string(m.version) != divnavVersion()) {
            spdlog::warn("[launch] {}@{} runs version {}, this host runs {}: a different build",
                         p.name, p.host, m.version, divnavVersion());
          }
          if (m.config_digest != p.digest) {
            spdlog::warn(
                "[launch] {}@{} runs another configuration than this layout gives it "
                "(digest {:016x}, expected {:016x})",
                p.name, p.host, static_cast<unsigned long long>(m.config_digest),
                static_cast<unsigned long long>(p.digest));
          }
        }
      }
    }
    if (!reported_missing_ && Clock::now() - start_ > std::chrono::seconds(10)) {
      reported_missing_ = true;
      for (const Proc& p : procs_) {
        if (!p.up) spdlog::warn("[launch] {}@{} is missing (no health after 10 s)", p.name, p.host);
      }
    }
  }

 private:
  struct Proc {
    std::string name, host;
    std::uint64_t digest = 0;
    bool up = false;
    bool skew_reported = false;
  };
  std::string this_host_;
  std::int64_t skew_bound_ns_;
  Clock::time_point start_;
  std::vector<Proc> procs_;
  bool reported_missing_ = false;
};

}  // namespace

std::string thisExecutable() {
  std::error_code ec;
  const fs::path real = fs::read_symlink("/proc/self/exe", ec);
  return !ec && fs::exists(real) ? real.string() : "/proc/self/exe";
}

Expected<Layout> parseLayout(const YAML::Node& layout) {
  if (!layout || !layout.IsMap()) return bad("layout must be a YAML map");
  Layout out;
  graph::ConfigFields f(layout, "layout");
  for (Status s : {f.get("name", out.name), f.get("restart_limit", out.restart_limit),
                   f.get("stop_timeout_ms", out.stop_timeout_ms),
                   f.get("clock_skew_bound_ms", out.clock_skew_bound_ms)}) {
    if (!s) return s;
  }
  (void)f.child("dds");
  (void)f.child("bridge");
  (void)f.child("processes");
  auto network = f.child("network");
  if (!network) return network.status();
  if (Status s = f.finish(); !s) return s;
  if (*network && !network->IsNull()) {
    auto n = parseNetworkConfig(*network);
    if (!n) return n.status();
    out.network = std::move(*n);
    if (layout["dds"] && layout["dds"]["config"]) {
      return bad(
          "layout: with 'network' the Cyclone config is generated per host; remove "
          "dds.config");
    }
  }
  if (out.restart_limit < 0 || out.stop_timeout_ms < 0 || !(out.clock_skew_bound_ms > 0.0)) {
    return bad("layout: restart_limit and stop_timeout_ms must be >= 0, clock_skew_bound_ms > 0");
  }
  const YAML::Node procs = layout["processes"];
  if (!procs || !procs.IsSequence() || procs.size() == 0) {
    return bad("layout: 'processes' must be a non-empty list");
  }
  for (const YAML::Node& p : procs) {
    graph::ConfigFields pf(p, "layout process");
    std::string pname, host;
    if (Status s = pf.get("name", pname); !s) return s;
    if (Status s = pf.get("host", host); !s) return s;
    (void)pf.child("stages");
    if (auto rt = pf.child("rt"); !rt) return rt.status();
    if (auto br = pf.child("bridge"); !br) return br.status();
    double health_ms = 0.0;
    if (Status s = pf.get("health_period_ms", health_ms); !s) return s;
    double clock_offset_ms = 0.0;
    if (Status s = pf.get("test_clock_offset_ms", clock_offset_ms); !s) return s;
    if (Status s = pf.finish(); !s) return s;
    if (pname.empty()) return bad("layout: every process needs a name");
    for (const auto& other : out.processes) {
      if (other.name == pname) return bad("layout: two processes are named '" + pname + "'");
    }
    YAML::Node cfg(YAML::NodeType::Map);
    cfg["name"] = pname;
    if (!host.empty()) cfg["host"] = host;
    if (layout["dds"]) cfg["dds"] = layout["dds"];
    if (layout["bridge"]) cfg["bridge"] = YAML::Clone(layout["bridge"]);
    if (p["bridge"] && !p["bridge"].IsMap()) {
      return bad("layout process '" + pname + "': 'bridge' must be a map");
    }
    if (p["bridge"]) {  // a process's own keys override the layout's
      if (!cfg["bridge"]) cfg["bridge"] = YAML::Node(YAML::NodeType::Map);
      for (const auto& kv : p["bridge"]) cfg["bridge"][kv.first.as<std::string>()] = kv.second;
    }
    if (p["health_period_ms"]) cfg["health_period_ms"] = p["health_period_ms"];
    if (p["test_clock_offset_ms"]) cfg["test_clock_offset_ms"] = p["test_clock_offset_ms"];
    if (p["rt"]) cfg["rt"] = p["rt"];
    cfg["stages"] = p["stages"];
    out.processes.push_back(Layout::Process{pname, host, cfg});
  }
  if (out.network) {
    for (const Layout::Process& p : out.processes) {
      if (out.network->hosts.count(p.host) == 0) {
        return bad("layout process '" + p.name + "': host '" + p.host +
                   "' is not in network.hosts");
      }
    }
  }
  if (layout["dds"]) {
    auto o = parseDdsOptions(layout["dds"], "layout dds");
    if (!o) return o.status();
    out.dds = *o;
  }
  return out;
}

Status checkLayoutProcesses(const Layout& layout, const ProcessCheck& check) {
  for (const Layout::Process& p : layout.processes) {
    if (Status s = check(p.config); !s) {
      return Status(s.code(), "layout process '" + p.name + "': " + s.message());
    }
  }
  return Status::ok();
}

Status runLayout(const YAML::Node& layout_node, const LaunchOptions& options) {
  auto parsed = parseLayout(layout_node);
  if (!parsed) return parsed.status();
  const Layout& layout = *parsed;
  const std::string& name = layout.name;
  const int restart_limit = layout.restart_limit;
  const int stop_timeout_ms = layout.stop_timeout_ms;
  const fs::path dir = options.work_dir.empty() ? fs::temp_directory_path() /
                                                      ("divnav-launch-" + std::to_string(getpid()))
                                                : fs::path(options.work_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status(ErrorCode::kIo, "cannot create " + dir.string());
  // This host's part: with --host, the processes of that host (every process then needs one);
  // without, every process, each of which must be on this machine.
  std::vector<const Layout::Process*> local, remote;
  for (const Layout::Process& p : layout.processes) {
    if (!options.host.empty()) {
      if (p.host.empty()) {
        return bad("layout process '" + p.name +
                   "' has no host: with --host every process needs "
                   "one");
      }
      (p.host == options.host ? local : remote).push_back(&p);
    } else if (isLocalHost(p.host)) {
      local.push_back(&p);
    } else {
      return bad("layout process '" + p.name + "': host '" + p.host +
                 "' is not this machine; start each host's part there with `divnav launch "
                 "LAYOUT --host NAME`");
    }
  }
  if (local.empty()) return bad("layout: no process on host '" + options.host + "'");
  // A layout with a network map: this host's Cyclone config, generated, for its processes and
  // for the launcher's own health reader.
  DdsOptions dds_options = layout.dds;
  std::string cyclone_path;
  if (layout.network) {
    if (options.host.empty()) {
      return bad(
          "layout: a layout with 'network' is started per host: divnav launch LAYOUT "
          "--host NAME");
    }
    auto xml = cycloneConfigXml(*layout.network, options.host);
    if (!xml) return xml.status();
    cyclone_path = (dir / ("cyclone-" + options.host + ".xml")).string();
    std::ofstream x(cyclone_path);
    x << *xml;
    if (!x) return Status(ErrorCode::kIo, "cannot write " + cyclone_path);
    dds_options.config_path = cyclone_path;
    spdlog::info("[launch] Cyclone config for host '{}' generated from the layout: {}",
                 options.host, cyclone_path);
  }
  std::vector<ChildProc> children;
  for (const Layout::Process* lp : local) {
    const Layout::Process& p = *lp;
    ChildProc c;
    c.name = p.name;
    c.config_path = (dir / (p.name + ".yaml")).string();
    YAML::Node cfg = YAML::Clone(p.config);
    if (!cyclone_path.empty()) cfg["dds"]["config"] = cyclone_path;
    std::ofstream out(c.config_path);
    out << cfg << "\n";
    if (!out) return Status(ErrorCode::kIo, "cannot write " + c.config_path);
    children.push_back(std::move(c));
  }
  const std::string exe = options.executable.empty() ? thisExecutable() : options.executable;
  // The whole layout is checked before anything starts: a config error is found here, once,
  // not by a child that is then restarted.
  if (options.validate) {
    if (Status s = checkLayoutProcesses(layout, options.validate); !s) return s;
  }
  // The launcher reads the stages' health on the layout's domain, for the table at the end.
  std::optional<DdsSession> session;
  std::optional<dds::HealthMonitor> health;
  {
    if (dds_options.enabled) {
      auto s = openDdsSession(dds_options, "launch");
      if (s) {
        session = std::move(*s);
        auto m = dds::HealthMonitor::create(session->participant);
        if (m) health = std::move(*m);
      }
      if (!health) spdlog::warn("[launch] no DDS session: no health table at the end");
    }
  }
  runtime::installShutdownHandlers();
  for (auto& c : children) {
    if (Status s = spawnChild(c, exe); !s) return s;
  }
  spdlog::info("[launch] layout '{}': {} process(es), restart limit {}", name, children.size(),
               restart_limit);
  RemoteWatch remote_watch(remote, options.host, layout.clock_skew_bound_ms);
  if (!remote.empty() && !health) {
    spdlog::warn("[launch] no DDS session: the other hosts' processes cannot be reported");
  }
  bool stopping = false;
  Clock::time_point stop_deadline{};
  for (;;) {
    if (!stopping && runtime::shutdownRequested()) {
      stopping = true;
      stop_deadline = Clock::now() + std::chrono::milliseconds(stop_timeout_ms);
      for (auto& c : children) {
        if (c.pid > 0) ::kill(c.pid, SIGTERM);
      }
      spdlog::info("[launch] stopping every process");
    }
    if (stopping && Clock::now() > stop_deadline) {
      for (auto& c : children) {
        if (c.pid > 0) ::kill(c.pid, SIGKILL);
      }
    }
    std::vector<pollfd> fds;
    for (auto& c : children) {
      if (c.out_fd >= 0) fds.push_back(pollfd{c.out_fd, POLLIN, 0});
    }
    if (!fds.empty())
      (void)poll(fds.data(), fds.size(), 100);
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (health) {
      health->poll();
      remote_watch.update(*health);
    }
    bool all_done = true;
    for (auto& c : children) {
      if (c.out_fd >= 0) forward(c);
      if (c.pid > 0) {
        int status = 0;
        if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
          if (c.out_fd >= 0) {
            while (forward(c)) {
            }
          }
          c.pid = -1;
          c.last_status = status;
          const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
          const bool config_error = WIFEXITED(status) && WEXITSTATUS(status) == kExitConfigError;
          if (WIFSIGNALED(status)) {
            spdlog::warn("[launch] {} died of signal {}", c.name, WTERMSIG(status));
          } else {
            spdlog::info("[launch] {} exited with {}", c.name, WEXITSTATUS(status));
          }
          if (stopping || clean) {
            c.done = true;
          } else if (config_error) {
            spdlog::error(
                "[launch] {} refused its configuration; not restarted (a config error "
                "is not a crash)",
                c.name);
            c.done = true;
          } else if (c.restarts < restart_limit) {
            ++c.restarts;
            spdlog::warn("[launch] restarting {} ({} of {})", c.name, c.restarts, restart_limit);
            if (Status s = spawnChild(c, exe); !s) {
              spdlog::error("[launch] {}", s.toString());
              c.done = true;
            }
          } else {
            spdlog::error("[launch] {} reached its restart limit ({}); not restarted", c.name,
                          restart_limit);
            c.done = true;
          }
        }
      }
      all_done = all_done && c.done && c.pid <= 0;
    }
    if (all_done) break;
  }
  if (health) {
    health->poll();
    const auto rows = health->rows();
    if (!rows.empty()) {
      std::fprintf(stdout, "[launch] stage health at exit:\n%s",
                   runtime::formatHealthTable(rows).c_str());
      for (const std::string& w : runtime::healthWarnings(rows)) {
        std::fprintf(stdout, "[launch] %s\n", w.c_str());
      }
      std::fflush(stdout);
    }
  }
  bool ok = true;
  for (const auto& c : children) {
    ok = ok && WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0;
  }
  if (!ok) return Status(ErrorCode::kUnavailable, "a process did not exit cleanly");
  return Status::ok();
}

}  // namespace divnav::host
