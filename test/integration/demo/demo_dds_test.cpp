// `divnav demo --seed 2` without --in-process: the real binary runs the eleven stages as separate
// `divnav process` children over DDS (its own discovery tag and domain), monitors them, and
// writes summary.json and pictures. Small settings keep it to about a minute on a loaded 2-core VM.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "divnav/sim/episode.hpp"
#include "divnav_process.hpp"
#include "sim_test_scenes.hpp"

namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& p) { return divnav::testing::readTextFile(p); }

/// Runs `divnav args...` with output to `log`; returns the exit status (-1 on timeout: killed).
int runDivnav(const std::vector<std::string>& args, const fs::path& log, double timeout_s) {
  return divnav::testing::runDivnav(DIVNAV_CLI, args, log, timeout_s);
}

TEST(DemoOverDds, RunsEveryStageAsAProcessAndWritesSummaryAndPictures) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("divnav-demo-test-" + std::to_string(getpid()) +
                                                    "-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  const fs::path log = dir / "demo.log";
  const int code =
      runDivnav({"demo", "--seed", "2", "--out", out.string(), "--step-budget", "40", "--period-ms",
                 "150", "--feature-dim", "64", "--image-px", "128", "--time-limit-s", "150",
                 "--dds-config", std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml"},
                log, 200.0);
  const std::string text = readFile(log);
  const std::string launch_log = readFile(out / "launch.log");
  ASSERT_EQ(code, 0) << text << "\n--- launch.log\n" << launch_log;
  ASSERT_TRUE(fs::exists(out / "layout.yaml"));
  ASSERT_TRUE(fs::exists(out / "summary.json")) << text;
  const auto summary = nlohmann::json::parse(readFile(out / "summary.json"));
  EXPECT_EQ(summary.at("mode"), "multi-process over DDS") << summary.dump(1);
  EXPECT_EQ(summary.at("dds").at("processes").get<int>(), 10);  // one per stage
  EXPECT_EQ(summary.at("dds").at("end"), "mission finished") << text << launch_log;
  const auto& targets = summary.at("episode").at("targets");
  ASSERT_EQ(targets.size(), 3u) << summary.dump(1);
  int attempted = 0;
  for (const auto& t : targets) {
    ASSERT_TRUE(t.contains("outcome")) << t.dump();
    EXPECT_FALSE(t.at("outcome").get<std::string>().empty());
    attempted += t.at("outcome") != "not_attempted" ? 1 : 0;
  }
  EXPECT_EQ(attempted, 3) << summary.dump(1);  // real-world protocol: every target is attempted
  EXPECT_GT(summary.at("episode").at("total_steps").get<int>(), 0) << summary.dump(1);
  const auto& pictures = summary.at("pictures");
  ASSERT_FALSE(pictures.empty());
  int present = 0;
  for (const auto& p : pictures) present += fs::exists(out / p.get<std::string>()) ? 1 : 0;
  EXPECT_EQ(present, static_cast<int>(pictures.size()));
  EXPECT_TRUE(fs::exists(out / "topdown_trajectory.png"));
  // Every stage ran as a process of its own (the query stage blends S_comb: no blend process).
  for (const char* stage : {"sim", "encode", "detect", "decompose", "validate", "integrate",
                            "update", "query", "select", "mission"}) {
    EXPECT_NE(launch_log.find(std::string("started ") + stage + " (pid "), std::string::npos)
        << stage << "\n"
        << launch_log;
  }
  EXPECT_EQ(launch_log.find("started blend (pid "), std::string::npos) << launch_log;
  std::error_code ec;
  if (!HasFailure()) fs::remove_all(dir, ec);
}

/// The distributed pipeline does what the lockstep graph does: in a small hand-made room (so the
/// episode does not depend on the house generator), the multi-process demo over DDS and the
/// in-process lockstep run end every target the same way, after the same number of steps and
/// the same path, the agent moves and reaches a target.
/// The small hand-made room and its three-target episode (so a run does not depend on the house
/// generator), in `dir`; returns the `divnav demo` arguments that run it.
std::vector<std::string> smallRoomDemo(const fs::path& dir) {
  using namespace divnav;
  const sim::Scene scene = sim::testing::makeTwoRemotesRoom();
  EXPECT_TRUE(sim::saveScene(scene, (dir / "room.json").string()).isOk());
  sim::Episode e;
  e.start = sim::AgentPose{3.0, 3.2, -1.5707963};
  auto target = [](const char* instruction, sim::InstructionKind kind, std::uint32_t id,
                   const char* category) {
    sim::EpisodeTarget t;
    t.instruction = instruction;
    t.kind = kind;
    t.instance_id = id;
    t.category = category;
    return t;
  };
  e.targets.push_back(target("navigate to the sofa", sim::InstructionKind::kSimple, 5, "sofa"));
  e.targets.push_back(target("find the table", sim::InstructionKind::kSimple, 4, "table"));
  sim::EpisodeTarget remote =
      target("find the remote on the sofa", sim::InstructionKind::kRelation, 7, "remote");
  remote.relation = "on";
  remote.reference = "sofa";
  remote.ambiguous_category = true;
  e.targets.push_back(remote);
  EXPECT_TRUE(sim::saveEpisodes({e}, (dir / "episode.json").string()).isOk());
  return {"demo",
          "--scene",
          (dir / "room.json").string(),
          "--episode",
          (dir / "episode.json").string(),
          "--step-budget",
          "60",
          "--feature-dim",
          "64",
          "--image-px",
          "128"};
}

/// `divnav demo ARGS --out DIR/NAME`; its summary.json (null if there is none).
nlohmann::json runDemo(const fs::path& dir, const std::vector<std::string>& common,
                       const std::string& name, const std::vector<std::string>& extra,
                       int* code_out = nullptr) {
  std::vector<std::string> args = common;
  args.push_back("--out");
  args.push_back((dir / name).string());
  args.insert(args.end(), extra.begin(), extra.end());
  const fs::path log = dir / (name + ".log");
  const int code = runDivnav(args, log, 300.0);
  if (code_out != nullptr) {
    *code_out = code;
  } else {
    EXPECT_EQ(code, 0) << readFile(log) << readFile(dir / name / "launch.log");
  }
  if (!fs::exists(dir / name / "summary.json")) return nullptr;
  return nlohmann::json::parse(readFile(dir / name / "summary.json"));
}

/// Both runs ended every target the same way, after the same steps and the same path.
void expectSameEpisode(const nlohmann::json& a_run, const nlohmann::json& b_run) {
  const auto& a = a_run.at("episode").at("targets");
  const auto& b = b_run.at("episode").at("targets");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].at("outcome"), b[i].at("outcome")) << "target " << i;
    EXPECT_EQ(a[i].at("steps"), b[i].at("steps")) << "target " << i;
    EXPECT_DOUBLE_EQ(a[i].at("path_length_m").get<double>(), b[i].at("path_length_m").get<double>())
        << "target " << i;
  }
  EXPECT_EQ(a_run.at("episode").at("total_steps"), b_run.at("episode").at("total_steps"));
}

TEST(DemoOverDds, DoesWhatTheLockstepRunDoes) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() /
                       ("divnav-demo-eq-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(dir);
  const std::vector<std::string> common = smallRoomDemo(dir);
  auto run = [&](const std::string& name, const std::vector<std::string>& extra) {
    return runDemo(dir, common, name, extra);
  };
  const auto lockstep = run("lockstep", {"--in-process"});
  const auto dds = run("dds", {"--period-ms", "100", "--dds-config",
                               std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml"});
  expectSameEpisode(lockstep, dds);
  const auto& a = lockstep.at("episode").at("targets");
  const auto& b = dds.at("episode").at("targets");
  ASSERT_EQ(b.size(), 3u);
  double moved_m = 0.0;
  int reached = 0;
  for (const auto& t : b) {
    moved_m += t.at("path_length_m").get<double>();
    reached += t.at("outcome") == "success" ? 1 : 0;
  }
  EXPECT_GT(moved_m, 0.5);
  EXPECT_GE(reached, 1) << dds.dump(1);
  // The health table of every stage process is in the summary.
  int stages = 0;
  for (const auto& h : dds.at("health")) {
    stages += h.at("stage").get<std::string>().find(".bridge") == std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(stages, 10) << dds.at("health").dump(1);
  std::printf("lockstep %s\ndds      %s\n", a.dump().c_str(), b.dump().c_str());
  std::error_code ec;
  if (!HasFailure()) fs::remove_all(dir, ec);
}

/// Two hosts (issue 15): the graph split by a layout between a "robot" and an "offboard" network
/// namespace joined by a veth pair (SIMULATED on this machine), each half started by `divnav
/// launch LAYOUT --host NAME` in its namespace with the Cyclone config the layout's network map
/// generates. The episode ends as the lockstep run ends it although the link is cut for 5 s in
/// the middle: nothing sent on a reliable topic during the cut is lost (the lease outlasts it, so
/// it is packet loss that the reliable protocol repairs). Each launcher reports the other host's
/// processes up; the namespaces are gone afterwards.
TEST(DemoOverDds, SplitAcrossTwoHostsDoesWhatTheLockstepRunDoesThroughAPartition) {
  if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
  if (access("/usr/sbin/ip", X_OK) != 0 && access("/sbin/ip", X_OK) != 0 &&
      access("/usr/bin/ip", X_OK) != 0 && access("/bin/ip", X_OK) != 0) {
    GTEST_SKIP() << "iproute2's ip is not installed";
  }
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() /
                       ("divnav-demo-2h-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(dir);
  const std::vector<std::string> common = smallRoomDemo(dir);
  int code = 0;
  const auto two = runDemo(
      dir, common, "two-hosts",
      {"--two-hosts", "--period-ms", "100", "--partition-s", "5", "--partition-at-frame", "15"},
      &code);
  const std::string log = readFile(dir / "two-hosts.log");
  if (code != 0 && log.find("cannot make the two network namespaces") != std::string::npos) {
    GTEST_SKIP() << "namespaces cannot be made here: " << log;
  }
  const std::string robot_log = readFile(dir / "two-hosts" / "launch-robot.log");
  const std::string off_log = readFile(dir / "two-hosts" / "launch-offboard.log");
  ASSERT_EQ(code, 0) << log << "\n--- robot\n" << robot_log << "\n--- offboard\n" << off_log;
  ASSERT_FALSE(two.is_null());
  const auto lockstep = runDemo(dir, common, "lockstep", {"--in-process"});
  ASSERT_FALSE(lockstep.is_null());
  expectSameEpisode(lockstep, two);
  EXPECT_EQ(two.at("dds").at("end"), "mission finished");

  // The partition happened, as long as asked, and the graph came back.
  const auto& th = two.at("two_hosts");
  EXPECT_TRUE(th.at("partitioned").get<bool>()) << th.dump(1);
  EXPECT_GE(th.at("down_ms").get<double>(), 5000.0);
  EXPECT_GE(th.at("cut_at_frame").get<int>(), 15);
  EXPECT_GE(th.at("link_recovered_ms").get<double>(), 0.0) << th.dump(1);
  EXPECT_GE(th.at("graph_recovered_ms").get<double>(), 0.0) << th.dump(1);
  EXPECT_EQ(th.at("mission_status_gaps").get<int>(), 0);
  // No stage lost an input; every stage process reported.
  int stages = 0;
  for (const auto& h : two.at("health")) {
    EXPECT_EQ(h.at("lost").get<int>(), 0) << h.dump();
    stages += h.at("stage").get<std::string>().find(".bridge") == std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(stages, 10);
  // The halves ran where the layout put them, and each launcher saw the other host's processes.
  for (const char* robot : {"sim", "encode", "detect", "integrate", "update"}) {
    EXPECT_NE(robot_log.find(std::string("started ") + robot + " (pid "), std::string::npos)
        << robot;
    EXPECT_NE(off_log.find(std::string("] ") + robot + "@robot is up"), std::string::npos)
        << robot << "\n"
        << off_log;
  }
  for (const char* off : {"decompose", "validate", "query", "select", "mission"}) {
    EXPECT_NE(off_log.find(std::string("started ") + off + " (pid "), std::string::npos) << off;
    EXPECT_NE(robot_log.find(std::string("] ") + off + "@offboard is up"), std::string::npos)
        << off;
  }
  // A hop that crossed the link during the cut waited for it: the offboard query stage's map
  // tiles from the robot (its hop summary, logged as it stopped).
  EXPECT_NE(off_log.find("hop divnav/map_tiles"), std::string::npos);
  // Cleaned up: no namespace of this run is left.
  EXPECT_FALSE(fs::exists("/run/netns/" + th.at("robot_ns").get<std::string>()));
  EXPECT_FALSE(fs::exists("/run/netns/" + th.at("offboard_ns").get<std::string>()));
  std::printf("two hosts %s\n", th.dump().c_str());
  std::error_code ec;
  if (!HasFailure()) fs::remove_all(dir, ec);
}
}  // namespace

namespace {

// demo and eval share one option set (stages/cli/run_options.hpp): a value out of its range is
// refused by both, before anything starts, with an error that names the option.
TEST(RunOptions, DemoAndEvalRefuseTheSameBadValuesNamingTheOption) {
  const fs::path dir =
      fs::temp_directory_path() / ("divnav_run_options_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--alpha", "1.5"}, "--alpha"},           {{"--blur-scale", "-1"}, "--blur-scale"},
      {{"--method", "other"}, "--method"},       {{"--query-scope", "primary"}, "--query-scope"},
      {{"--step-budget", "0"}, "--step-budget"}, {{"--period-ms", "0"}, "--period-ms"},
  };
  for (const std::string command : {"demo", "eval"}) {
    for (const auto& [args, option] : bad) {
      std::vector<std::string> all = {command, "--out", (dir / "out").string()};
      if (command == "eval")
        all = {command, "--json", (dir / "e.json").string(), "--episodes", "1"};
      all.insert(all.end(), args.begin(), args.end());
      const fs::path log = dir / "log.txt";
      EXPECT_EQ(runDivnav(all, log, 60.0), 2) << command << " " << option;
      EXPECT_NE(readFile(log).find(option), std::string::npos) << command << ": " << readFile(log);
    }
  }
  EXPECT_FALSE(fs::exists(dir / "e.json"));  // nothing ran, nothing was written
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace
