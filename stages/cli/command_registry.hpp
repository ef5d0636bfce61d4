#pragma once
/// @file command_registry.hpp
/// Subcommands of the `divnav` program register themselves from their own .cpp file:
///   static void setupFoo(CLI::App& app) { auto* cmd = app.add_subcommand("foo", "...");
///                                         cmd->callback([] { divnav::cli::setExitCode(runFoo());
///                                         }); }
///   DIVNAV_CLI_COMMAND(setupFoo);

#include <CLI/CLI.hpp>
#include <vector>

namespace divnav::cli {

using CommandSetup = void (*)(CLI::App& app);

/// All registered subcommand setups, in registration order. NOT thread safe (static init only).
std::vector<CommandSetup>& commandRegistry();

struct CommandRegistration {
  explicit CommandRegistration(CommandSetup setup) { commandRegistry().push_back(setup); }
};

/// The process exit code a subcommand's callback reports (default 0).
void setExitCode(int code);
int exitCode();

}  // namespace divnav::cli

#define DIVNAV_CLI_COMMAND(fn) \
  static const ::divnav::cli::CommandRegistration divnav_cli_registration_##fn { fn }
