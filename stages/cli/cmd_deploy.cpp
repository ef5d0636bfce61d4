// `divnav deploy systemd LAYOUT --host NAME --out DIR`: systemd units that start one host's part
// of a layout on boot (stages/host systemd_units.hpp); every process config is checked first, as
// `divnav launch` checks it. `divnav deploy cyclone LAYOUT --host NAME`: that host's Cyclone
// config from the layout's network map (cyclone_config.hpp).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "command_registry.hpp"
#include "divnav/host/cyclone_config.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/host/systemd_units.hpp"
#include "process_check.hpp"

namespace {

/// The layout file as YAML, or nullopt (logged, exit code 2).
std::optional<YAML::Node> loadLayoutFile(const std::string& path) {
  auto layout = divnav::host::loadYamlFile(path);
  if (!layout) {
    spdlog::error("{}", layout.status().toString());
    divnav::cli::setExitCode(2);
    return std::nullopt;
  }
  return *layout;
}

void addSystemd(CLI::App& deploy) {
  static std::string layout_path;
  static divnav::host::SystemdOptions options;
  auto* cmd = deploy.add_subcommand("systemd", "systemd units that start a host's part on boot");
  cmd->add_option("layout", layout_path, "Layout YAML")->required();
  cmd->add_option("--host", options.host, "The layout host to write units for (default: all)");
  cmd->add_option("--out", options.out_dir, "Output folder")->required();
  cmd->add_option("--executable", options.executable,
                  "The divnav binary the units run (default: this one)");
  cmd->add_option("--base-dir", options.base_dir,
                  "Folder the layout's relative paths are relative to (default: the current one)");
  cmd->callback([] {
    const auto layout = loadLayoutFile(layout_path);
    if (!layout) return;
    if (options.executable.empty()) options.executable = divnav::host::thisExecutable();
    options.check = divnav::cli::builtinProcessCheck();
    auto files = divnav::host::writeSystemdUnits(*layout, options);
    if (!files) {
      spdlog::error("{}", files.status().toString());
      divnav::cli::setExitCode(2);
      return;
    }
    for (const std::string& f : *files) std::printf("wrote %s\n", f.c_str());
    const std::string& target = files->back();
    std::printf(
        "install:\n  sudo cp %s/*.service %s/*.target /etc/systemd/system/\n"
        "  sudo systemctl daemon-reload\n  sudo systemctl enable --now %s\n",
        options.out_dir.c_str(), options.out_dir.c_str(),
        std::filesystem::path(target).filename().c_str());
  });
}

void addCyclone(CLI::App& deploy) {
  static std::string layout_path, host, out_path;
  auto* cmd = deploy.add_subcommand(
      "cyclone", "The Cyclone DDS config of one host, from the layout's network map");
  cmd->add_option("layout", layout_path, "Layout YAML")->required();
  cmd->add_option("--host", host, "The layout host")->required();
  cmd->add_option("--out", out_path, "Output XML file (default: standard output)");
  cmd->callback([] {
    const auto layout = loadLayoutFile(layout_path);
    if (!layout) return;
    auto parsed = divnav::host::parseLayout(*layout);
    if (!parsed) {
      spdlog::error("{}", parsed.status().toString());
      divnav::cli::setExitCode(2);
      return;
    }
    if (!parsed->network) {
      spdlog::error("{}: the layout has no 'network' map (docs/deploy.md)", layout_path);
      divnav::cli::setExitCode(2);
      return;
    }
    auto xml = divnav::host::cycloneConfigXml(*parsed->network, host);
    if (!xml) {
      spdlog::error("{}", xml.status().toString());
      divnav::cli::setExitCode(2);
      return;
    }
    if (out_path.empty()) {
      std::fputs(xml->c_str(), stdout);
      return;
    }
    std::ofstream out(out_path);
    out << *xml;
    if (!out) {
      spdlog::error("cannot write {}", out_path);
      divnav::cli::setExitCode(1);
      return;
    }
    std::printf("wrote %s\n", out_path.c_str());
  });
}

void setupDeploy(CLI::App& app) {
  auto* deploy = app.add_subcommand("deploy", "Write deployment files for a layout");
  deploy->require_subcommand(1);
  addSystemd(*deploy);
  addCyclone(*deploy);
}

}  // namespace

DIVNAV_CLI_COMMAND(setupDeploy);
