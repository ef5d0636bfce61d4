// The launcher's checks before and after it starts processes (stages/host/launcher): a layout
// is validated whole before anything starts, and a child that refuses its configuration is not
// restarted as if it had crashed. The children here are shell scripts, not `divnav process`.
#include "divnav/host/launcher.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "divnav/graph/stage_registry.hpp"

namespace divnav::host {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("divnav_launcher_" + std::to_string(::getpid()) + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A child that counts its starts in `count` and exits with `code`.
std::string script(const fs::path& dir, const fs::path& count, int code) {
  const fs::path p = dir / "child.sh";
  std::ofstream(p) << "#!/bin/sh\necho started >> " << count.string() << "\nexit " << code << "\n";
  ::chmod(p.c_str(), 0755);
  return p.string();
}

int lines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

const char* kLayout =
    "{name: t, restart_limit: 3, dds: {enabled: false}, processes: ["
    "{name: good, stages: [{type: select}]},"
    "{name: bad, stages: [{type: selcet}]}]}";

TEST(Launcher, ALayoutIsCheckedWholeBeforeAnythingStarts) {
  const fs::path dir = tempDir("whole");
  LaunchOptions o;
  o.executable = script(dir, dir / "count", 0);
  o.work_dir = (dir / "work").string();
  graph::StageRegistry registry;
  ASSERT_TRUE(graph::registerCoreStages(registry).isOk());
  o.validate = [&](const YAML::Node& process) {
    return ProcessHost::create(process, registry).status();
  };
  const Status s = runLayout(YAML::Load(kLayout), o);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("layout process 'bad'"), std::string::npos) << s.toString();
  EXPECT_NE(s.message().find("selcet"), std::string::npos) << s.toString();
  EXPECT_EQ(lines(dir / "count"), 0) << "a process was started";
  fs::remove_all(dir);
}

TEST(Launcher, AChildThatRefusesItsConfigIsNotRestarted) {
  const fs::path dir = tempDir("config");
  LaunchOptions o;
  o.executable = script(dir, dir / "count", kExitConfigError);
  o.work_dir = (dir / "work").string();
  const Status s = runLayout(
      YAML::Load("{name: t, restart_limit: 3, dds: {enabled: false}, processes: [{name: a, "
                 "stages: [{type: select}]}]}"),
      o);
  EXPECT_FALSE(s.isOk());
  EXPECT_EQ(lines(dir / "count"), 1);
  // A crash (any other failure) is restarted up to the limit: the check is real.
  const fs::path dir2 = tempDir("crash");
  o.executable = script(dir2, dir2 / "count", 1);
  o.work_dir = (dir2 / "work").string();
  EXPECT_FALSE(runLayout(YAML::Load("{name: t, restart_limit: 3, dds: {enabled: false}, "
                                    "processes: [{name: a, stages: [{type: select}]}]}"),
                         o)
                   .isOk());
  EXPECT_EQ(lines(dir2 / "count"), 4);
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

TEST(Launcher, HostStartsOnlyThatHostsPart) {
  const fs::path dir = tempDir("host");
  LaunchOptions o;
  o.executable = script(dir, dir / "count", 0);
  o.work_dir = (dir / "work").string();
  const YAML::Node layout = YAML::Load(
      "{name: t, dds: {enabled: false}, processes: ["
      "{name: a, host: robot, stages: [{type: select}]},"
      "{name: b, host: robot, stages: [{type: select}]},"
      "{name: c, host: offboard, stages: [{type: select}]}]}");
  o.host = "robot";
  EXPECT_TRUE(runLayout(layout, o).isOk());
  EXPECT_EQ(lines(dir / "count"), 2);
  EXPECT_TRUE(fs::exists(dir / "work" / "a.yaml"));
  EXPECT_FALSE(fs::exists(dir / "work" / "c.yaml"));
  o.host = "offboard";
  EXPECT_TRUE(runLayout(layout, o).isOk());
  EXPECT_EQ(lines(dir / "count"), 3);
  // A host with nothing to run, a process without a host under --host, and a remote host
  // without --host are errors before anything starts.
  o.host = "nowhere";
  EXPECT_FALSE(runLayout(layout, o).isOk());
  const YAML::Node no_host = YAML::Load(
      "{name: t, dds: {enabled: false}, processes: [{name: a, host: robot, stages: []},"
      "{name: b, stages: []}]}");
  o.host = "robot";
  EXPECT_NE(runLayout(no_host, o).message().find("'b' has no host"), std::string::npos);
  o.host.clear();
  EXPECT_NE(runLayout(layout, o).message().find("--host"), std::string::npos);
  EXPECT_EQ(lines(dir / "count"), 3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace divnav::host
