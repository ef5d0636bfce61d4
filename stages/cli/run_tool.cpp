#include "run_tool.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>

extern char** environ;

namespace divnav::cli {

namespace {

/// posix_spawnp of `args` with the file actions `fa` (destroyed here); the spawn's error code.
int spawnWith(const std::vector<std::string>& args, posix_spawn_file_actions_t& fa, pid_t& pid) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  const int rc = posix_spawnp(&pid, a[0].c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc;
}

}  // namespace

Expected<pid_t> spawnTool(const std::vector<std::string>& args, const std::string& log) {
  if (args.empty()) return Status(ErrorCode::kInvalidArgument, "spawnTool: no command");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  if (const int rc = spawnWith(args, fa, pid); rc != 0) {
    return Status(ErrorCode::kIo, "cannot start " + args[0] + ": " + std::strerror(rc));
  }
  return pid;
}

int runTool(const std::vector<std::string>& args, std::string* out) {
  if (args.empty()) return 127;
  int fds[2];
  if (pipe(fds) != 0) return 127;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  pid_t pid = -1;
  const int rc = spawnWith(args, fa, pid);
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, buf + n);
  close(fds[0]);
  if (rc != 0) return 127;
  int status = 0;
  waitpid(pid, &status, 0);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

Status tool(const std::vector<std::string>& args) {
  std::string out;
  const int rc = runTool(args, &out);
  if (rc == 0) return Status::ok();
  std::string cmd;
  for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + a;
  return Status(ErrorCode::kIo, "`" + cmd + "` failed (" + std::to_string(rc) + "): " + out);
}

bool haveTool(const std::string& name) {
  for (const char* dir : {"/usr/sbin/", "/usr/bin/", "/sbin/", "/bin/"}) {
    if (access((std::string(dir) + name).c_str(), X_OK) == 0) return true;
  }
  return false;
}

}  // namespace divnav::cli
