// The `divnav` program: one binary, one subcommand per job (see `divnav --help`).
#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "command_registry.hpp"

namespace divnav::cli {

std::vector<CommandSetup>& commandRegistry() {
  static std::vector<CommandSetup> registry;
  return registry;
}

namespace {
int g_exit_code = 0;
}  // namespace

void setExitCode(int code) { g_exit_code = code; }
int exitCode() { return g_exit_code; }

}  // namespace divnav::cli

int main(int argc, char** argv) {
  spdlog::cfg::load_env_levels();  // SPDLOG_LEVEL=debug (or e.g. "warn,mission=debug")
  CLI::App app{"divnav: DIV-Nav open-vocabulary multi-object navigation"};
  app.require_subcommand(1);
  for (auto setup : divnav::cli::commandRegistry()) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return divnav::cli::exitCode();
}
