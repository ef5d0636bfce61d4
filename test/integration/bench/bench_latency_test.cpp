// The latency harness is checked against what it must see: a known delay injected into one stage
// (test_delay_ms) shows up in that stage's tick time and in the end-to-end figure behind it, not in
// the one before it; a frame that is not sent whole shows up as lost; the DDS layouts report every
// stage, process and hop. Generous bounds: the machine may be loaded (this is not a speed test).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json runBench(const std::string& args) {
  const fs::path out = fs::temp_directory_path() / ("divnav_bench_" + std::to_string(getpid()) +
                                                    "_" + std::to_string(std::rand()) + ".json");
  const std::string cmd = std::string(DIVNAV_CLI) +
                          " bench latency --no-progress --rate 10 --map-size 64 --feature-dim 16 " +
                          args + " --json " + out.string() + " > " + out.string() + ".log 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream log_text;
  log_text << std::ifstream(out.string() + ".log").rdbuf();
  const std::string log = log_text.str();
  EXPECT_EQ(rc, 0) << cmd << "\n" << log;
  if (!in) {
    ADD_FAILURE() << "no JSON from " << cmd << "\n" << log;
    return json::object();
  }
  json j = json::parse(in);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(out.string() + ".log", ec);
  return j;
}

const json& stage(const json& layout, const std::string& name) {
  for (const auto& s : layout.at("stages")) {
    if (s.at("stage") == name) return s;
  }
  static const json none = json::object();
  ADD_FAILURE() << "no stage " << name << " in " << layout.dump(1);
  return none;
}

/// --replay FILE: the frames of a recording (here of a short demo, as a user makes one) go
/// through the graph instead of the synthetic ones, their sizes taken from the recording; frame
/// k is recorded frame k mod their number. A file that is not a recording is refused before
/// anything runs.
TEST(BenchLatency, ReplaysTheFramesOfARecording) {
  const fs::path dir =
      fs::temp_directory_path() / ("divnav_bench_replay_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path rec = dir / "demo.mcap";
  const std::string demo =
      std::string(DIVNAV_CLI) + " demo --seed 2 --out " + (dir / "demo").string() +
      " --step-budget 4 --period-ms 100 --feature-dim 16 --image-px 64"
      " --record " +
      rec.string() + " --record-topics observation,patch_embeddings,pose --dds-config " +
      DIVNAV_SOURCE_DIR + "/deploy/cyclone/loopback.xml > " + (dir / "demo.log").string() + " 2>&1";
  ASSERT_EQ(std::system(demo.c_str()), 0) << demo;
  const json j = runBench("--layout in-process --frames 20 --replay " + rec.string());
  ASSERT_EQ(j.at("layouts").size(), 1u);
  const json& l = j.at("layouts")[0];
  EXPECT_EQ(l.at("obs_to_combined").at("sent"), 20);
  EXPECT_EQ(l.at("obs_to_combined").at("lost"), 0) << l.dump(1);
  EXPECT_EQ(l.at("obs_to_candidates").at("lost"), 0);
  const json& c = j.at("config");
  EXPECT_EQ(c.at("replay").at("file"), rec.string());
  const int recorded = c.at("replay").at("recorded_frames").get<int>();
  EXPECT_GE(recorded, 5);  // the demo's 13 steps, as many as were recorded whole
  EXPECT_LE(recorded, 20);
  EXPECT_EQ(c.at("image"), "64x64") << c.dump(1);  // the recording's, not the default 64x48
  EXPECT_EQ(c.at("feature_dim"), 16);
  const std::string bad = std::string(DIVNAV_CLI) + " bench latency --replay " + DIVNAV_SOURCE_DIR +
                          "/README.md > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
  std::error_code ec;
  if (!HasFailure()) fs::remove_all(dir, ec);
}

TEST(BenchLatency, WarmupFramesRunButAreLeftOutOfTheFigures) {
  // Frame 2 dropped inside the warm-up: not lost in the figures; frame 6 after it: lost.
  const json j = runBench(
      "--layout in-process --frames 12 --warmup 4 --test-drop-frame 2 --test-drop-frame 6");
  ASSERT_EQ(j.at("layouts").size(), 1u);
  const json& l = j.at("layouts")[0];
  EXPECT_EQ(j.at("config").at("warmup_frames"), 4);
  EXPECT_EQ(l.at("obs_to_combined").at("sent"), 8);
  EXPECT_EQ(l.at("obs_to_combined").at("received"), 7) << l.dump(1);
  EXPECT_EQ(l.at("obs_to_combined").at("lost"), 1);
  EXPECT_EQ(l.at("per_frame_obs_to_combined_ms").size(), 12u);
  EXPECT_EQ(l.at("per_frame_obs_to_combined_ms")[2].get<double>(), -1.0);
  // The figures are the measured frames' own: their max is the series' max after the warm-up.
  double max_after = 0.0;
  for (std::size_t i = 4; i < 12; ++i) {
    max_after = std::max(max_after, l.at("per_frame_obs_to_combined_ms")[i].get<double>());
  }
  EXPECT_NEAR(l.at("obs_to_combined").at("max_ms").get<double>(), max_after, 1e-6);
  const std::string bad = std::string(DIVNAV_CLI) +
                          " bench latency --layout in-process --frames 4 --warmup 4 > /dev/null "
                          "2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
}

TEST(BenchLatency, AnInjectedDelayShowsUpWhereItIsAndADroppedFrameAsLost) {
  const json base = runBench("--layout in-process --frames 16");
  const json slow =
      runBench("--layout in-process --frames 16 --test-delay select:40 --test-drop-frame 5");
  ASSERT_EQ(base.at("layouts").size(), 1u);
  ASSERT_EQ(slow.at("layouts").size(), 1u);
  const json& b = base.at("layouts")[0];
  const json& s = slow.at("layouts")[0];
  // Every frame came back without the faults; the dropped one (no patch embeddings) is lost.
  EXPECT_EQ(b.at("obs_to_combined").at("sent"), 16);
  EXPECT_EQ(b.at("obs_to_combined").at("lost"), 0);
  EXPECT_EQ(b.at("obs_to_candidates").at("lost"), 0);
  EXPECT_EQ(s.at("obs_to_combined").at("sent"), 16);
  EXPECT_EQ(s.at("obs_to_combined").at("received"), 15);
  EXPECT_EQ(s.at("obs_to_combined").at("lost"), 1);
  EXPECT_EQ(s.at("obs_to_candidates").at("lost"), 1);
  EXPECT_EQ(slow.at("config").at("test_drop_frames"), json::array({5}));
  // The per-frame series (0-based like --test-drop-frame): the dropped frame is -1, every
  // other one came back.
  const json& series = s.at("per_frame_obs_to_combined_ms");
  ASSERT_EQ(series.size(), 16u);
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (i == 5) {
      EXPECT_EQ(series[i].get<double>(), -1.0);
    } else {
      EXPECT_GT(series[i].get<double>(), 0.0) << i;
    }
  }
  // The delay is select's: its tick takes it, and the candidates (after select) come that much
  // later; S_comb (before select) does not.
  const double select_tick = stage(s, "select").at("tick_p50_ms").get<double>();
  EXPECT_GE(select_tick, 0.6 * 40) << s.dump(1);
  EXPECT_LT(stage(b, "select").at("tick_p50_ms").get<double>(), 20.0) << b.dump(1);
  const double extra = s.at("obs_to_candidates").at("p50_ms").get<double>() -
                       b.at("obs_to_candidates").at("p50_ms").get<double>();
  EXPECT_GE(extra, 0.6 * 40) << s.dump(1);
  EXPECT_LE(extra, 40 + 60) << s.dump(1);
  const double comb_extra = s.at("obs_to_combined").at("p50_ms").get<double>() -
                            b.at("obs_to_combined").at("p50_ms").get<double>();
  EXPECT_LT(comb_extra, 0.6 * 40) << s.dump(1);
  // The timeline of one frame: every stage's tick that carried it, select's holding the delay,
  // and the candidates back after select's tick ended. Each tick ends after the frame's stamp.
  // The stages before select start after it too (each is released by the frame's own data);
  // select's tick may have started up to the delay earlier: the delay is slept at the start of
  // the tick (inside its measured time), and the frame may arrive during that sleep.
  const json& t = s.at("timeline");
  ASSERT_EQ(t.at("stages").size(), 4u) << t.dump(1);
  for (const auto& span : t.at("stages")) {
    const bool delayed = span.at("stage") == "select";
    EXPECT_GE(span.at("start_ms").get<double>(), delayed ? -40.0 - 5.0 : 0.0) << t.dump(1);
    EXPECT_GE(span.at("end_ms").get<double>(), 0.0) << t.dump(1);
    EXPECT_GE(span.at("end_ms").get<double>(), span.at("start_ms").get<double>());
  }
  const json& select = t.at("stages")[3];
  EXPECT_EQ(select.at("stage"), "select");
  EXPECT_GE(select.at("end_ms").get<double>() - select.at("start_ms").get<double>(), 0.9 * 40)
      << t.dump(1);
  EXPECT_GE(t.at("candidates_back_ms").get<double>(), select.at("end_ms").get<double>() - 1.0);
}

TEST(BenchLatency, PerStageLayoutReportsEveryStageProcessAndHop) {
  const json j = runBench("--layout per-stage --frames 8");
  ASSERT_EQ(j.at("layouts").size(), 1u);
  const json& l = j.at("layouts")[0];
  EXPECT_EQ(l.at("layout"), "per-stage");
  EXPECT_EQ(l.at("obs_to_combined").at("received"), 8) << l.dump(1);
  EXPECT_EQ(l.at("processes").size(), 4u);
  for (const char* name : {"integrate", "update", "query", "select"}) {
    EXPECT_GT(stage(l, name).at("ticks").get<int>(), 0) << name;
  }
  bool tiles = false;
  for (const auto& h : l.at("hops")) tiles = tiles || h.at("topic") == "map_tiles";
  EXPECT_TRUE(tiles) << l.at("hops").dump(1);
  for (const auto& p : l.at("processes")) EXPECT_GT(p.at("peak_rss_mib").get<double>(), 0.0);
}

// A layout file runs as written (here the five stages of the design, blend its own process), with
// the harness's map and rate put into its stages.
TEST(BenchLatency, ALayoutFileRunsItsProcesses) {
  const std::string file = std::string(DIVNAV_SOURCE_DIR) + "/deploy/layouts/per-process.yaml";
  const json j = runBench("--layout " + file + " --frames 8");
  ASSERT_EQ(j.at("layouts").size(), 1u);
  const json& l = j.at("layouts")[0];
  EXPECT_EQ(l.at("layout"), file);
  EXPECT_EQ(l.at("processes").size(), 5u);
  EXPECT_EQ(l.at("obs_to_combined").at("received"), 8) << l.dump(1);
  EXPECT_EQ(l.at("obs_to_candidates").at("received"), 8) << l.dump(1);
  EXPECT_GT(stage(l, "blend").at("ticks").get<int>(), 0);
}

/// --shm runs the DDS layouts over Cyclone's iceoryx transport: with a RouDi on the host (started
/// here as a user would, with the shipped pools) every frame comes back, and Cyclone made an
/// iceoryx subscriber for each bridged reader (its `shm` trace says so; it makes none for a QoS
/// iceoryx cannot carry). Without a RouDi the bench refuses at once, saying how to start one.
TEST(BenchLatency, SharedMemoryLayoutRunsOverIceoryx) {
  const fs::path dir = fs::temp_directory_path() / ("divnav_bench_shm_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string no_roudi = std::string(DIVNAV_CLI) +
                               " bench latency --layout per-stage --shm --frames 2 > " +
                               (dir / "no_roudi.log").string() + " 2>&1";
  const bool roudi_running = std::system("pgrep -x iox-roudi > /dev/null") == 0;
  if (!roudi_running) {
    EXPECT_NE(std::system(no_roudi.c_str()), 0);
    std::stringstream text;
    text << std::ifstream(dir / "no_roudi.log").rdbuf();
    EXPECT_NE(text.str().find("iox-roudi -c deploy/iceoryx/roudi.toml"), std::string::npos)
        << text.str();
  }
  pid_t roudi = -1;
  if (!roudi_running) {
    ASSERT_EQ(std::system("command -v iox-roudi > /dev/null"), 0)
        << "iox-roudi missing: deploy/setup.sh installs the iceoryx package";
    const std::string log = (dir / "roudi.log").string();
    const std::string toml = std::string(DIVNAV_SOURCE_DIR) + "/deploy/iceoryx/roudi.toml";
    roudi = fork();
    ASSERT_GE(roudi, 0);
    if (roudi == 0) {
      std::freopen(log.c_str(), "w", stdout);
      std::freopen(log.c_str(), "a", stderr);
      execlp("iox-roudi", "iox-roudi", "-c", toml.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    bool ready = false;
    for (int i = 0; i < 200 && !ready; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::stringstream text;
      text << std::ifstream(log).rdbuf();
      ready = text.str().find("RouDi is ready for clients") != std::string::npos;
    }
    ASSERT_TRUE(ready) << "RouDi did not start";
  }
  // Cyclone's shm trace of every process, one file per process id, a folder per run.
  std::stringstream xml;
  xml << std::ifstream(std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml").rdbuf();
  auto runTraced = [&](const std::string& name, const std::string& args) {
    const fs::path traces = dir / name;
    fs::create_directories(traces);
    std::string cfg = xml.str();
    const std::string trace = "<Tracing><Category>shm</Category><OutputFile>" + traces.string() +
                              "/cdds-${CYCLONEDDS_PID}.log</OutputFile></Tracing>";
    cfg.insert(cfg.rfind("</Domain>"), trace);
    std::ofstream(traces / "cyclone.xml") << cfg;
    return runBench(args + " --dds-config " + (traces / "cyclone.xml").string());
  };
  auto tracesOf = [&](const std::string& name) {
    std::string all;
    for (const auto& f : fs::directory_iterator(dir / name)) {
      if (f.path().filename().string().rfind("cdds-", 0) != 0) continue;
      std::stringstream text;
      text << std::ifstream(f.path()).rdbuf();
      all += text.str();
    }
    return all;
  };
  auto hasIceoryxReader = [](const std::string& traces, const std::string& topic) {
    return traces.find("Reader's topic name will be DDS:Cyclone:divnav/" + topic) !=
           std::string::npos;
  };
  const json j = runTraced("all", "--layout per-stage --shm --frames 8");
  const json sj = runTraced("sensors", "--layout per-stage --shm --shm-sensors-only --frames 8");
  if (roudi > 0) {  // after the bench exited: RouDi terminates the processes registered with it
    kill(roudi, SIGINT);
    waitpid(roudi, nullptr, 0);
  }
  ASSERT_EQ(j.at("layouts").size(), 1u);
  const json& l = j.at("layouts")[0];
  EXPECT_EQ(l.at("layout"), "per-stage (shm)");
  EXPECT_TRUE(j.at("config").at("shared_memory").get<bool>());
  EXPECT_EQ(l.at("obs_to_combined").at("received"), 8) << l.dump(1);
  EXPECT_EQ(l.at("obs_to_candidates").at("received"), 8) << l.dump(1);
  const std::string traces = tracesOf("all");
  for (const char* topic : {"observation", "patch_embeddings", "cell_measurements", "map_tiles",
                            "combined_map", "exploration_layers", "pose", "candidates"}) {
    EXPECT_TRUE(hasIceoryxReader(traces, topic)) << topic << " has no iceoryx subscriber";
  }
  // Sensors only: the frames over iceoryx, every other topic not (UDP, its own QoS).
  ASSERT_EQ(sj.at("layouts").size(), 1u);
  const json& sl = sj.at("layouts")[0];
  EXPECT_EQ(sl.at("layout"), "per-stage (shm sensors)");
  EXPECT_TRUE(sj.at("config").at("shared_memory_sensors_only").get<bool>());
  EXPECT_EQ(sl.at("obs_to_candidates").at("received"), 8) << sl.dump(1);
  const std::string sensor_traces = tracesOf("sensors");
  for (const char* topic : {"observation", "patch_embeddings", "pose"}) {
    EXPECT_TRUE(hasIceoryxReader(sensor_traces, topic)) << topic << " has no iceoryx subscriber";
  }
  for (const char* topic :
       {"cell_measurements", "map_tiles", "combined_map", "exploration_layers", "candidates"}) {
    EXPECT_FALSE(hasIceoryxReader(sensor_traces, topic)) << topic << " went over iceoryx";
  }
  std::error_code ec;
  if (!HasFailure()) fs::remove_all(dir, ec);
}

TEST(BenchLatency, BadOptionsAreRefusedNamingThem) {
  const std::string cmd =
      std::string(DIVNAV_CLI) + " bench latency --layout nowhere --frames 2 > /dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string bad_delay = std::string(DIVNAV_CLI) +
                                " bench latency --layout in-process --test-delay mission:5 "
                                "> /dev/null 2>&1";
  EXPECT_NE(std::system(bad_delay.c_str()), 0);
  const std::string no_file = std::string(DIVNAV_CLI) +
                              " bench latency --layout /nonexistent/layout.yaml --frames 2 "
                              "> /dev/null 2>&1";
  EXPECT_NE(std::system(no_file.c_str()), 0);
  const std::string sensors_without_shm =
      std::string(DIVNAV_CLI) +
      " bench latency --layout per-stage --shm-sensors-only > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(sensors_without_shm.c_str())), 2);
}

}  // namespace
