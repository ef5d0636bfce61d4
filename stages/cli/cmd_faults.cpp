// `divnav faults list|run`: the fault-injection scenarios of faults.hpp on the command line.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "command_registry.hpp"
#include "faults.hpp"

namespace {

struct FaultsOptions {
  divnav::cli::FaultRunOptions run;
  std::vector<std::string> scenarios{"all"};
  std::string json_path;
  bool quiet = false;
};

int runList() {
  for (const auto& s : divnav::cli::faultScenarios()) {
    std::printf("%-22s %-10s %s\n", s.name.c_str(), s.family.c_str(), s.description.c_str());
  }
  return 0;
}

/// 0: every scenario ran and passed; 1: one failed; 77: none failed but some could not run here.
int runFaults(FaultsOptions& o) {
  o.run.progress = !o.quiet;
  std::vector<std::string> names;
  for (const auto& s : o.scenarios) {
    std::stringstream list(s);
    for (std::string n; std::getline(list, n, ',');) {
      if (!n.empty()) names.push_back(n);
    }
  }
  auto results = divnav::cli::runFaultScenarios(names, o.run);
  if (!results) {
    spdlog::error("{}", results.status().toString());
    return 2;
  }
  std::printf("%s", divnav::cli::formatFaultTable(*results).c_str());
  if (!o.json_path.empty()) {
    std::ofstream out(o.json_path);
    out << divnav::cli::faultResultsToJson(*results, o.run).dump(2) << "\n";
    if (!out) {
      spdlog::error("faults: cannot write {}", o.json_path);
      return 2;
    }
  }
  bool failed = false, skipped = false;
  for (const auto& r : *results) {
    failed = failed || (r.ran && !r.pass());
    skipped = skipped || !r.ran;
  }
  return failed ? 1 : skipped ? 77 : 0;
}

void setupFaults(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "faults",
      "Fault-injection scenarios against the stage processes over DDS (SIMULATION workload)");
  cmd->require_subcommand(1);
  auto* list = cmd->add_subcommand("list", "The scenarios and their families");
  list->callback([] { divnav::cli::setExitCode(runList()); });
  auto o = std::make_shared<FaultsOptions>();
  auto* run = cmd->add_subcommand(
      "run", "Run scenarios: start the layout isolated, stream frames, inject, measure, clean up");
  run->add_option("--scenario", o->scenarios,
                  "Scenario names, families or 'all' (comma-separated or repeated)")
      ->delimiter(',');
  run->add_option("--layout", o->run.layout_file,
                  "A `divnav launch` layout (default: one process per core stage)");
  run->add_option("--json", o->json_path, "Write the results as JSON");
  run->add_option("--period-ms", o->run.period_ms, "Stage and frame period (default 625: 1.6 Hz)");
  run->add_option("--frames", o->run.frames, "Frames of the stream per scenario");
  run->add_option("--fault-frame", o->run.fault_frame, "The fault comes after this frame");
  run->add_option("--stall-s", o->run.stall_s, "SIGSTOP and 10x burst length (s)");
  run->add_option("--bound-scale", o->run.bound_scale,
                  "Multiply the time bounds of the verdicts (1: the acceptance figures)");
  run->add_option("--dds-config", o->run.cyclone_config, "Cyclone XML (default: loopback.xml)");
  run->add_option("--work-dir", o->run.work_dir, "Where the runs keep their files");
  run->add_flag("--keep-files", o->run.keep_files, "Keep logs and layouts of every run");
  run->add_flag("--quiet", o->quiet, "No progress lines");
  run->callback([o] { divnav::cli::setExitCode(runFaults(*o)); });
}

DIVNAV_CLI_COMMAND(setupFaults);

}  // namespace
