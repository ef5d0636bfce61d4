// `divnav stage NAME --config FILE` (one stage in this process) and `divnav process --config FILE`
// (several stages in this process), both over DDS unless the config says dds: {enabled: false}.
#include <spdlog/spdlog.h>
#include <sys/prctl.h>

#include "command_registry.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/runtime/shutdown.hpp"
#include "process_check.hpp"

namespace {

int runProcess(const YAML::Node& config) {
  const divnav::graph::StageRegistry* registry = divnav::cli::builtinRegistry();
  if (registry == nullptr) return 1;  // logged
  auto host = divnav::host::ProcessHost::create(config, *registry);
  if (!host) {
    spdlog::error("{}", host.status().toString());
    return divnav::host::kExitConfigError;  // the launcher does not restart a config error
  }
  // "dv-<process>" as the process name (top, ps -o comm, the journal's _COMM).
  const std::string comm = ("dv-" + (*host)->name()).substr(0, 15);
  (void)prctl(PR_SET_NAME, comm.c_str(), 0, 0, 0);
  divnav::runtime::installShutdownHandlers();
  if (divnav::Status s = (*host)->start(); !s) {
    spdlog::error("[{}] {}", (*host)->name(), s.toString());
    (*host)->stop();
    return 3;
  }
  (*host)->runUntilShutdown();
  (*host)->stop();
  return 0;
}

void setupStage(CLI::App& app) {
  static std::string name;
  static std::string config_path;
  auto* cmd = app.add_subcommand(
      "stage", "Run one stage (integrate, update, query, blend, select, ...) over DDS");
  cmd->add_option("name", name, "Stage type")->required();
  cmd->add_option("--config", config_path, "YAML: the stage's keys, plus optional dds/bridge")
      ->required();
  cmd->callback([] {
    YAML::Node stage;
    if (!config_path.empty()) {
      auto file = divnav::host::loadYamlFile(config_path);
      if (!file) {
        spdlog::error("{}", file.status().toString());
        divnav::cli::setExitCode(2);
        return;
      }
      stage = *file;
    }
    if (stage && !stage.IsNull() && !stage.IsMap()) {
      spdlog::error("{}: must be a YAML map", config_path);
      divnav::cli::setExitCode(2);
      return;
    }
    YAML::Node process(YAML::NodeType::Map);
    YAML::Node stage_only(YAML::NodeType::Map);
    for (const auto& kv : stage) {
      if (!kv.first.IsScalar()) {
        spdlog::error("{}: every key must be a name (found a key that is not)", config_path);
        divnav::cli::setExitCode(2);
        return;
      }
      const std::string& key = kv.first.Scalar();
      if (key == "dds" || key == "bridge" || key == "health_period_ms") {
        process[key] = kv.second;
      } else {
        stage_only[key] = kv.second;
      }
    }
    if (!stage_only["type"]) stage_only["type"] = name;
    process["name"] = name;
    process["stages"].push_back(stage_only);
    divnav::cli::setExitCode(runProcess(process));
  });
}

void setupProcess(CLI::App& app) {
  static std::string config_path;
  auto* cmd = app.add_subcommand("process", "Run the stages of one process (a layout entry)");
  cmd->add_option("--config", config_path, "Process YAML (name, dds, bridge, stages)")->required();
  cmd->callback([] {
    auto file = divnav::host::loadYamlFile(config_path);
    if (!file) {
      spdlog::error("{}", file.status().toString());
      divnav::cli::setExitCode(2);
      return;
    }
    divnav::cli::setExitCode(runProcess(*file));
  });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupStage);
DIVNAV_CLI_COMMAND(setupProcess);
