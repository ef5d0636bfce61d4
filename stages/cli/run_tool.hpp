#pragma once
// Running a system tool (ip, nft, systemd-analyze) from a `divnav` command: no shell, output
// captured, the exit code or a Status that quotes the command and what it printed.
#include <sys/types.h>

#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::cli {

/// Runs `args` (args[0] looked up on PATH), waits; its stdout+stderr go to `out` if given.
/// Returns the exit code (127: could not start; 128+N: killed by signal N).
int runTool(const std::vector<std::string>& args, std::string* out = nullptr);

/// runTool, as a Status: kIo with the command line and its output unless it exited 0.
Status tool(const std::vector<std::string>& args);

/// Starts `args` (args[0] looked up on PATH) without waiting, its stdout and stderr into the file
/// `log` (created or truncated). The caller waits for (or kills) the returned pid.
Expected<pid_t> spawnTool(const std::vector<std::string>& args, const std::string& log);

/// True if `name` is an executable in /usr/sbin, /usr/bin, /sbin or /bin.
bool haveTool(const std::string& name);

}  // namespace divnav::cli
