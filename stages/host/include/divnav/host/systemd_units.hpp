#pragma once
/// @file systemd_units.hpp
/// `divnav deploy systemd LAYOUT --host NAME --out DIR`: systemd units that start one host's part
/// of a layout on boot, one service per process plus a target for the host:
///
///   DIR/<process>.yaml                     the process config (as `divnav launch` writes it;
///                                          the Cyclone config path made absolute)
///   DIR/divnav-<layout>-<process>.service  `divnav process --config DIR/<process>.yaml`,
///                                          Restart=on-failure, not for a config error (exit
///                                          78), StartLimitBurst = the layout's restart_limit,
///                                          CYCLONEDDS_URI, and the limits the process's `rt:`
///                                          needs (LimitMEMLOCK, LimitRTPRIO, CPUAffinity)
///   DIR/divnav-<layout>-<host>.target      wants every service of the host; WantedBy
///                                          multi-user.target
///   DIR/cyclone.xml                        the host's Cyclone config, when the layout has a
///                                          `network:` map (cyclone_config.hpp)
///
/// Install: copy DIR/*.service DIR/*.target to /etc/systemd/system, `systemctl daemon-reload`,
/// `systemctl enable --now divnav-<layout>-<host>.target` (docs/deploy.md).

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "divnav/core/status.hpp"
#include "divnav/host/launcher.hpp"

namespace divnav::host {

struct SystemdOptions {
  std::string host;        ///< The layout host whose processes get units ("" : every process).
  std::string out_dir;     ///< Where the files go (created).
  std::string executable;  ///< The `divnav` binary the units run (an absolute path).
  /// Relative paths in the layout (the Cyclone config) are relative to this folder (the repo
  /// root for the shipped layouts).
  std::string base_dir;
  /// Checks every process config before anything is written (checkLayoutProcesses); empty: none.
  ProcessCheck check;
};

/// Writes the units and configs; returns the paths written. The layout is checked as
/// parseLayout() does, and each process by `check`; kInvalidArgument for a host with no process.
Expected<std::vector<std::string>> writeSystemdUnits(const YAML::Node& layout,
                                                     const SystemdOptions& options);

/// "a-b_c": the characters systemd unit names keep; any other character becomes '-'.
std::string unitNamePart(const std::string& text);

}  // namespace divnav::host
