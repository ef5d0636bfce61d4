#pragma once
/// @file divnav_process.hpp
/// The tests that run the real `divnav` binary as a child (demo, layouts over DDS): start it
/// with its output to a log file, wait for it with a deadline, read the log. Header only.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace divnav::testing {

/// `cli args...` started in the background (this process's environment), stdout and stderr to
/// `log`. The child's pid, -1 if it could not be started.
inline pid_t spawnDivnav(const std::string& cli, const std::vector<std::string>& args,
                         const std::filesystem::path& log) {
  std::vector<std::string> all = {cli};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, cli.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

/// Waits for `pid` up to timeout_s. Past it: SIGINT (divnav stops its children), up to grace_s
/// more, then SIGKILL. The exit code; 128 if a signal ended it; -1 if the deadline did.
inline int waitDivnav(pid_t pid, double timeout_s, double grace_s = 20.0) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGINT);
  const auto grace = clock::now() + std::chrono::duration<double>(grace_s);
  while (clock::now() < grace) {
    if (waitpid(pid, &status, WNOHANG) == pid) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

/// `cli args...` to the end (waitDivnav); -2 if it could not be started.
inline int runDivnav(const std::string& cli, const std::vector<std::string>& args,
                     const std::filesystem::path& log, double timeout_s) {
  const pid_t pid = spawnDivnav(cli, args, log);
  return pid < 0 ? -2 : waitDivnav(pid, timeout_s);
}

/// A whole text file ("" if it cannot be read).
inline std::string readTextFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace divnav::testing
