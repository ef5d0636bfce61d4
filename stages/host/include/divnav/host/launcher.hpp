#pragma once
/// @file launcher.hpp
/// `divnav launch LAYOUT`: starts one `divnav process` child per process of a layout, forwards
/// their output line by line with a "[process] " prefix, restarts a child that dies (crash or
/// signal) up to restart_limit times, and on SIGINT/SIGTERM stops every child (SIGTERM, then
/// SIGKILL after stop_timeout_ms).
///
/// Layout (YAML map):
///   name: robot-offboard
///   restart_limit: 3            # per process (default 3)
///   stop_timeout_ms: 10000
///   clock_skew_bound_ms: 250    # report another host's clock further off (default 250)
///   dds: {domain: 0, config: deploy/cyclone/loopback.xml}   # copied into every process
///   bridge: {durable_depth: 256}                            # likewise
///   network: {hosts: {robot: {address: 10.0.0.2, interface: eth0}, ...}}   # optional:
///                  # the Cyclone config of each host generated from it (cyclone_config.hpp)
///   processes:
///     - name: robot
///       host: robot             # optional; `divnav launch LAYOUT --host robot` starts robot's
///                               # processes only (without --host every process must be local)
///       rt: {priority: 10, cpus: [1], mlockall: true}   # optional (realtime.hpp)
///       bridge: {max_blocking_ms: 500}   # optional; its keys override the layout's
///       stages: [{type: integrate}, {type: update, checkpoint_path: /tmp/map.ckpt.d}]

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "divnav/core/status.hpp"
#include "divnav/host/cyclone_config.hpp"
#include "divnav/host/process_host.hpp"

namespace divnav::host {

/// The exit status of a `divnav process` whose configuration is wrong (sysexits EX_CONFIG): the
/// launcher does not restart it.
inline constexpr int kExitConfigError = 78;

/// Checks one process config (what `divnav process` would refuse), without starting anything.
using ProcessCheck = std::function<Status(const YAML::Node& process_config)>;

struct LaunchOptions {
  /// The `divnav` binary to run (default: this executable, by its real path).
  std::string executable;
  std::string work_dir;  ///< Where process configs are written (default: a temp folder).
  /// Start this host's part of the layout (its processes' `host:`), and report the other hosts'
  /// processes (up, missing, their build and configuration) from the health topic. Empty: every
  /// process, each on this machine.
  std::string host;
  /// Checks every process config of the layout (checkLayoutProcesses) before anything starts;
  /// empty: no check here (each child checks its own).
  ProcessCheck validate;
};

/// A checked layout: what runLayout() starts.
struct Layout {
  struct Process {
    std::string name;
    std::string host;   ///< The layout's `host:` ("" if none).
    YAML::Node config;  ///< The `divnav process` config of this process (name, dds, bridge, ...).
  };
  std::string name = "layout";
  int restart_limit = 3;
  int stop_timeout_ms = 10000;
  /// The other hosts' clocks may differ from this one's by this much before it is reported. The
  /// estimate includes the transit and up to one launcher poll (100 ms): keep the bound above.
  double clock_skew_bound_ms = 250.0;
  DdsOptions dds;  ///< The layout's dds map (the launcher reads health on it).
  /// The `network:` map (cyclone_config.hpp): the Cyclone config is generated per host.
  std::optional<NetworkConfig> network;
  std::vector<Process> processes;
};

/// This executable by its real path (what `ps`, `top` and the journal should show for a child);
/// /proc/self/exe if that cannot be read or the file was replaced while running ("(deleted)").
std::string thisExecutable();

/// Checks a layout (unknown keys, types, bounds, process names, hosts) without starting anything.
/// Errors: kInvalidArgument naming the key. The stages are checked by each process, not here.
Expected<Layout> parseLayout(const YAML::Node& layout);

/// Every process of `layout` through `check`, the other hosts' parts too; the first error, with
/// the name of its process.
Status checkLayoutProcesses(const Layout& layout, const ProcessCheck& check);

/// Runs the layout until shutdown is requested or every process has exited for good. Returns ok if
/// every child finally exited with status 0.
Status runLayout(const YAML::Node& layout, const LaunchOptions& options);

}  // namespace divnav::host
