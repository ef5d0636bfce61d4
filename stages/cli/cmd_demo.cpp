// `divnav demo`: SIMULATION ONLY. Generates a simulated house, runs one 3-target episode with
// natural-language instructions through the whole dataflow graph (sim, decompose, validate,
// encode, detect, integrate, update, query, select, mission) and writes DIR/summary.json
// plus pictures: the top-down map with the trajectory, S_i and S_comb per target, and the camera
// frame at each FOUND. Progress (target, step, distance, state) is printed while it runs.
//
// Default: every stage in its own process over Cyclone DDS (demo_over_dds.hpp: a generated
// DIR/layout.yaml run by `divnav launch`, a frame per --period-ms, this process a monitor over
// DDS). --in-process: all stages in this process, in lockstep on simulated time (eval::runEpisode).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "command_registry.hpp"
#include "demo_over_dds.hpp"
#include "demo_pictures.hpp"
#include "divnav/eval/episode_runner.hpp"
#include "health_json.hpp"
#include "run_options.hpp"

namespace {

using namespace divnav;

struct DemoOptions {
  std::uint64_t seed = 1;
  std::string out_dir = "demo-out";
  bool in_process = false;
  cli::RunOptions run;
  cli::DemoDdsOptions dds;  ///< out_dir is set from --out.
  bool every_step = false;
  std::string scene_path;    ///< A saved house (scene JSON) instead of the generated one.
  std::string episode_path;  ///< Its episodes file (the first episode is run).
};

int runDemo(const DemoOptions& o) {
  // All three targets are attempted (the real-world protocol).
  auto run_config = cli::toRunConfig(o.run, eval::Protocol::kRealWorld);
  const Status dds_check = cli::checkDdsOptions(o.dds);
  if (run_config && dds_check && o.in_process && o.dds.two_hosts) {
    spdlog::error("demo: --two-hosts runs processes over DDS; it does not go with --in-process");
    return 2;
  }
  if (run_config && dds_check && o.in_process && !o.dds.record_path.empty()) {
    spdlog::error("demo: --record records DDS topics; it does not go with --in-process");
    return 2;
  }
  if (run_config && dds_check && o.dds.partition_s > 0 && !o.dds.two_hosts) {
    spdlog::error("demo: --partition-s needs --two-hosts (the link it cuts)");
    return 2;
  }
  if (!run_config || !dds_check) {
    spdlog::error("demo: {}", (!run_config ? run_config.status() : dds_check).message());
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) {
    spdlog::error("demo: cannot create \"{}\": {}", o.out_dir, ec.message());
    return 1;
  }
  Expected<eval::GeneratedEpisode> gen = Status(ErrorCode::kInternal, "no episode");
  if (o.scene_path.empty() != o.episode_path.empty()) {
    spdlog::error("demo: --scene and --episode go together");
    return 2;
  }
  if (!o.scene_path.empty()) {
    auto scene = sim::loadScene(o.scene_path);
    auto episodes = scene ? sim::loadEpisodes(o.episode_path)
                          : Expected<std::vector<sim::Episode>>(scene.status());
    if (!episodes || episodes->empty()) {
      spdlog::error("demo: {}",
                    episodes ? "the episodes file has no episode" : episodes.status().toString());
      return 1;
    }
    eval::GeneratedEpisode g;
    g.episode = episodes->front();
    g.scene = std::make_shared<const sim::Scene>(std::move(*scene));
    gen = std::move(g);
  } else {
    gen = eval::generateEpisode(o.seed);
  }
  if (!gen) {
    spdlog::error("demo: {}", gen.status().toString());
    return 1;
  }
  std::printf("demo (SIMULATED house, seed %llu): %zu rooms, %zu instances; method %s\n",
              static_cast<unsigned long long>(o.seed), gen->scene->rooms.size(),
              gen->scene->instances.size(), o.run.method.c_str());
  for (std::size_t i = 0; i < gen->episode.targets.size(); ++i) {
    const auto& t = gen->episode.targets[i];
    std::printf("  target %zu [%s]: \"%s\"\n", i + 1, eval::kindLabel(t.kind),
                t.instruction.c_str());
  }
  const eval::EpisodeRunConfig& rc = *run_config;
  eval::EpisodeTrace trace;
  nav::MissionState last_state = nav::MissionState::kIdle;
  int last_target = -1;
  auto on_status = [&](const dataflow::MissionStatusMsg& s) {
    const bool change = s.state != last_state || s.target_index != last_target;
    if (change || s.step % 25 == 0 || o.every_step) {
      std::printf("  [target %d/%d] step %4llu  %-21s distance %s  \"%s\"\n", s.target_index + 1,
                  s.target_count, static_cast<unsigned long long>(s.step),
                  nav::missionStateName(s.state),
                  s.distance_to_goal_m >= 0 ? fmt::format("{:5.2f} m", s.distance_to_goal_m).c_str()
                                            : "    -  ",
                  s.instruction.c_str());
      std::fflush(stdout);
    }
    last_state = s.state;
    last_target = s.target_index;
  };
  cli::DemoDdsInfo dds_info;
  Expected<eval::EpisodeResult> r = Status(ErrorCode::kInternal, "not run");
  const bool env_level = std::getenv("SPDLOG_LEVEL") != nullptr;  // the user's choice wins
  if (o.in_process) {
    if (!env_level) spdlog::set_level(spdlog::level::warn);
    r = eval::runEpisode(gen->scene, gen->episode, rc, &trace, on_status);
  } else {
    // Bridge deadline / liveliness notices while the processes come up are expected: errors only.
    if (!env_level) spdlog::set_level(spdlog::level::err);
    cli::DemoDdsOptions dop = o.dds;
    dop.out_dir = o.out_dir;
    r = cli::runEpisodeOverDds(*gen, rc, dop, &trace, on_status, &dds_info);
  }
  if (!r) {
    spdlog::error("demo: {}", r.status().toString());
    return 1;
  }

  // Pictures.
  const std::string dir = o.out_dir;
  nlohmann::json pictures =
      cli::writeDemoPictures(*gen->scene, gen->episode, trace, rc.map.grid, rc.image_px, dir);
  nlohmann::json summary;
  summary["simulated"] = true;
  summary["seed"] = o.seed;
  summary["method"] = o.run.method;
  summary["mode"] =
      o.in_process ? "in-process lockstep (simulated time)" : "multi-process over DDS";
  if (!o.in_process) {
    summary["dds"] = {{"domain", dds_info.domain},
                      {"tag", dds_info.tag},
                      {"processes", dds_info.processes},
                      {"period_ms", o.dds.period_ms},
                      {"layout", "layout.yaml"},
                      {"log", std::filesystem::path(dds_info.log_path).filename().string()},
                      {"end", dds_info.end_reason}};
    nlohmann::json hops = nlohmann::json::array();
    for (const auto& h : dds_info.hops) {
      hops.push_back({{"topic", h.topic},
                      {"from_host", h.from_host},
                      {"count", h.count},
                      {"p50_us", h.p50_us},
                      {"p99_us", h.p99_us},
                      {"max_us", h.max_us},
                      {"mean_bytes", h.mean_bytes}});
    }
    summary["dds"]["hops_to_monitor"] = hops;
    if (!o.dds.record_path.empty()) {
      summary["dds"]["recorded"] = {{"file", o.dds.record_path},
                                    {"messages", dds_info.recorded_messages},
                                    {"bytes", dds_info.recorded_bytes}};
    }
    if (dds_info.two_hosts) {
      const cli::TwoHostInfo& t = dds_info.two_host;
      summary["two_hosts"] = {
          {"simulated", "two network namespaces on one machine, joined by a veth pair"},
          {"robot_ns", t.robot_ns},
          {"offboard_ns", t.offboard_ns},
          {"offboard_log", std::filesystem::path(dds_info.offboard_log_path).filename().string()},
          {"lease_ms", t.lease_ms},
          {"partitioned", t.partitioned},
          {"cut_at_frame", t.cut_at_frame},
          {"down_ms", t.down_ms},
          {"link_recovered_ms", t.link_recovered_ms},
          {"graph_recovered_ms", t.graph_recovered_ms},
          {"mission_status_gaps", t.status_gaps}};
    }
  }
  summary["episode"] = nlohmann::json::parse(eval::episodeToJson(*r));
  summary["health"] = cli::healthToJson(trace.health);
  nlohmann::json qs = nlohmann::json::array();
  for (const auto& t : trace.targets) qs.push_back(t.query_texts);
  summary["query_sets"] = qs;
  summary["pictures"] = pictures;
  std::ofstream(dir + "/summary.json") << summary.dump(1) << "\n";
  if (!trace.health.empty()) {
    std::printf("demo: stage health at the end:\n%s",
                runtime::formatHealthTable(trace.health).c_str());
    for (const std::string& w : runtime::healthWarnings(trace.health)) {
      std::printf("demo: %s\n", w.c_str());
    }
  }
  int found = 0;
  for (const auto& t : r->targets) found += t.outcome == eval::TargetOutcome::kSuccess ? 1 : 0;
  std::printf("demo: %d/%zu targets found correctly (", found, r->targets.size());
  for (std::size_t i = 0; i < r->targets.size(); ++i) {
    std::printf("%s%s", i ? ", " : "", eval::targetOutcomeName(r->targets[i].outcome));
  }
  std::printf("), %d agent steps, %.1f s; wrote %s/summary.json and %zu pictures\n", r->total_steps,
              r->wall_s, dir.c_str(), pictures.size());
  if (!o.in_process && dds_info.end_reason != "mission finished") {
    std::printf("demo: the mission did not finish (%s); exit status 3\n",
                dds_info.end_reason.c_str());
    return 3;
  }
  return 0;
}

void setupDemo(CLI::App& app) {
  auto opt = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand(
      "demo", "SIMULATION ONLY: one 3-target episode in a generated house, with pictures");
  cmd->add_option("--seed", opt->seed, "House seed");
  cmd->add_option("--scene", opt->scene_path,
                  "A saved house (scene JSON) instead of a generated one");
  cmd->add_option("--episode", opt->episode_path, "With --scene: its episodes JSON (the first)");
  cmd->add_option("--out", opt->out_dir, "Output folder");
  cmd->add_flag("--in-process", opt->in_process, "All stages in this process (lockstep)");
  cli::addRunOptions(*cmd, opt->run);
  cli::addDdsRunOptions(*cmd, opt->dds, "Multi-process: ");
  cmd->add_flag("--two-hosts", opt->dds.two_hosts,
                "Multi-process, SIMULATED robot + offboard PC on this machine (root): two network "
                "namespaces joined by a veth pair, the graph split by host, each half started by "
                "`divnav launch --host`");
  cmd->add_option("--partition-s", opt->dds.partition_s,
                  "With --two-hosts: cut the link for this long (a partition) during the episode")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--partition-at-frame", opt->dds.partition_at_frame,
                  "With --partition-s: cut it once this frame is seen")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--record", opt->dds.record_path,
                  "Multi-process: record the run's DDS topics into this MCAP file");
  cmd->add_option("--record-topics", opt->dds.record_topics,
                  "With --record: only these topics (e.g. observation,mission_status)")
      ->delimiter(',');
  cmd->add_option("--lease-ms", opt->dds.lease_ms,
                  "With --two-hosts: the Cyclone lease (0: 5 s longer than the partition)")
      ->check(CLI::Range(0, 60000));
  cmd->add_flag("--every-step", opt->every_step,
                "Print the mission status of every step (to compare two runs line by line)");
  cmd->callback([opt] { divnav::cli::setExitCode(runDemo(*opt)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupDemo);
