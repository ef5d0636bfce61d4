#pragma once
/// @file process_check.hpp
/// The builtin stage registry, made once, and the check `divnav process` makes of its config,
/// for the commands that check whole layouts before anything starts or is written (`launch`,
/// `deploy systemd`).

#include <spdlog/spdlog.h>

#include <memory>

#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/ros2/ingest_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"

namespace divnav::cli {

/// registerBuiltinStages() and the ROS 2 stages into a registry made on first use; nullptr (logged)
/// if it fails.
inline const graph::StageRegistry* builtinRegistry() {
  static const std::unique_ptr<graph::StageRegistry> registry = [] {
    auto r = std::make_unique<graph::StageRegistry>();
    for (Status s : {graph::registerBuiltinStages(*r), ros2::registerRos2Stages(*r)}) {
      if (!s) {
        spdlog::error("stage registry: {}", s.toString());
        return std::unique_ptr<graph::StageRegistry>();
      }
    }
    return r;
  }();
  return registry.get();
}

/// ProcessHost::create over the builtin registry: a process config `divnav process` would run.
inline host::ProcessCheck builtinProcessCheck() {
  return [](const YAML::Node& process) {
    const graph::StageRegistry* registry = builtinRegistry();
    if (registry == nullptr) return Status(ErrorCode::kInternal, "no stage registry (see the log)");
    return host::ProcessHost::create(process, *registry).status();
  };
}

}  // namespace divnav::cli
