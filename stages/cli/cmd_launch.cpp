// `divnav launch LAYOUT`: one `divnav process` per process of a layout (deploy/layouts/), logs
// forwarded with a prefix, crashed processes restarted up to the layout's limit, all stopped on
// SIGINT/SIGTERM.
#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/host/process_host.hpp"
#include "process_check.hpp"

namespace {

void setupLaunch(CLI::App& app) {
  static std::string layout_path;
  static divnav::host::LaunchOptions options;
  auto* cmd = app.add_subcommand("launch", "Run a deployment layout (deploy/layouts/*.yaml)");
  cmd->add_option("layout", layout_path, "Layout YAML")->required();
  cmd->add_option("--work-dir", options.work_dir, "Where the per-process configs are written");
  cmd->add_option("--host", options.host,
                  "Start this host's processes (their `host:` in the layout) and report the "
                  "other hosts' ones from the health topic");
  cmd->callback([] {
    auto layout = divnav::host::loadYamlFile(layout_path);
    if (!layout) {
      spdlog::error("{}", layout.status().toString());
      divnav::cli::setExitCode(2);
      return;
    }
    // Every process config is checked as `divnav process` would, before anything starts.
    options.validate = divnav::cli::builtinProcessCheck();
    if (divnav::Status s = divnav::host::runLayout(*layout, options); !s) {
      spdlog::error("launch: {}", s.toString());
      divnav::cli::setExitCode(1);
    }
  });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupLaunch);
