// `divnav demo`: SIMULATION ONLY. Generates a simulated house, runs one 3-target episode with
// natural-language instructions through the whole dataflow graph (sim, decompose, validate,
// encode, detect, integrate, update, query, blend, select, mission) and writes DIR/summary.json
// plus pictures: the top-down map with the trajectory, S_i and S_comb per target, and the camera
// frame at each FOUND. Progress (target, step, distance, state) is printed while it runs.
//
// The stages run co-located in one process, in lockstep on simulated time (--in-process, the only
// mode implemented here; the multi-process DDS layout is `divnav launch`, see docs/deploy.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "command_registry.hpp"
#include "divnav/eval/episode_runner.hpp"
#include "divnav/io/map_layer_image.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/sim_image_export.hpp"

namespace {

using namespace divnav;

struct DemoOptions {
  std::uint64_t seed = 1;
  std::string out_dir = "demo-out";
  bool in_process = false;
  std::string method = "divnav";
  int step_budget = 500;
  int image_px = 256;
  int feature_dim = 768;
};

Status writeLayer(const std::string& path, const std::vector<float>& values, const GridGeometry& g,
                  const io::GridBox& box) {
  if (values.size() != static_cast<std::size_t>(g.cellCount()) || box.empty()) {
    return Status(ErrorCode::kInvalidArgument, "no map for " + path);
  }
  auto crop = io::cropToBoundingBox(values.data(), g.size_x, g.size_y, box);
  if (!crop) return crop.status();
  std::vector<std::uint8_t> valid(crop->size());
  for (std::size_t i = 0; i < crop->size(); ++i) valid[i] = (*crop)[i] != 0.0f ? 1 : 0;
  io::FalseColourOptions fo;
  fo.pixels_per_cell = 3;
  return io::writeFalseColourPng(path, crop->data(), box.size_x, box.size_y, valid.data(), fo);
}

int runDemo(const DemoOptions& o) {
  auto method = graph::missionMethodFromName(o.method);
  if (!method) {
    spdlog::error("demo: --method must be divnav or onemap");
    return 2;
  }
  if (!o.in_process) {
    spdlog::warn(
        "demo: the multi-process DDS run of the demo is not implemented in `divnav demo`; "
        "running every stage in this process (as with --in-process)");
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) {
    spdlog::error("demo: cannot create \"{}\": {}", o.out_dir, ec.message());
    return 1;
  }
  auto gen = eval::generateEpisode(o.seed, 3);
  if (!gen) {
    spdlog::error("demo: {}", gen.status().toString());
    return 1;
  }
  std::printf("demo (SIMULATED house, seed %llu): %zu rooms, %zu instances; method %s\n",
              static_cast<unsigned long long>(o.seed), gen->scene->rooms.size(),
              gen->scene->instances.size(), o.method.c_str());
  for (std::size_t i = 0; i < gen->episode.targets.size(); ++i) {
    const auto& t = gen->episode.targets[i];
    std::printf("  target %zu [%s]: \"%s\"\n", i + 1, eval::kindLabel(t.kind),
                t.instruction.c_str());
  }
  eval::EpisodeRunConfig rc;
  rc.method = *method;
  rc.protocol = eval::Protocol::kRealWorld;  // all three targets are attempted
  rc.step_budget = o.step_budget;
  rc.image_px = o.image_px;
  rc.map.feature_dim = o.feature_dim;
  eval::EpisodeTrace trace;
  std::string last_state;
  int last_target = -1;
  auto on_status = [&](const dataflow::MissionStatusMsg& s) {
    const bool change = s.state != last_state || s.target_index != last_target;
    if (change || s.step % 25 == 0) {
      std::printf("  [target %d/%d] step %4llu  %-21s distance %s  \"%s\"\n", s.target_index + 1,
                  s.target_count, static_cast<unsigned long long>(s.step), s.state.c_str(),
                  s.distance_to_goal_m >= 0 ? fmt::format("{:5.2f} m", s.distance_to_goal_m).c_str()
                                            : "    -  ",
                  s.instruction.c_str());
      std::fflush(stdout);
    }
    last_state = s.state;
    last_target = s.target_index;
  };
  spdlog::set_level(spdlog::level::warn);
  auto r = eval::runEpisode(gen->scene, gen->episode, rc, &trace, on_status);
  if (!r) {
    spdlog::error("demo: {}", r.status().toString());
    return 1;
  }

  // Pictures.
  const std::string dir = o.out_dir;
  sim::TopDownOptions td;
  td.agent_radius_m = 0.05;
  for (std::size_t i = 0; i < trace.trajectory.size(); i += 4)
    td.agents.push_back(trace.trajectory[i]);
  if (!trace.trajectory.empty()) td.agents.push_back(trace.trajectory.back());
  for (const auto& t : gen->episode.targets) td.highlight_ids.push_back(t.instance_id);
  if (Status s = sim::writeTopDownPng(*gen->scene, dir + "/topdown_trajectory.png", td); !s) {
    spdlog::warn("demo: {}", s.toString());
  }
  const GridGeometry& g = rc.map.grid;
  // Crop all maps to the observed part (non-zero S_comb of any target), plus a margin.
  std::vector<std::uint8_t> any(static_cast<std::size_t>(g.cellCount()), 0);
  for (const auto& t : trace.targets) {
    for (std::size_t c = 0; c < t.s_comb.size() && c < any.size(); ++c) {
      any[c] |= t.s_comb[c] != 0.0f ? 1 : 0;
    }
  }
  const io::GridBox box = io::boundingBoxOfMask(any.data(), g.size_x, g.size_y, 5);
  sim::RendererConfig rcfg;
  rcfg.camera.width_px = o.image_px;
  rcfg.camera.height_px = o.image_px;
  auto renderer = sim::Renderer::create(*gen->scene, rcfg);
  nlohmann::json pictures = nlohmann::json::array();
  pictures.push_back("topdown_trajectory.png");
  for (std::size_t i = 0; i < trace.targets.size(); ++i) {
    const auto& t = trace.targets[i];
    const std::string p = "target" + std::to_string(i + 1);
    if (writeLayer(dir + "/" + p + "_s_comb.png", t.s_comb, g, box)) {
      pictures.push_back(p + "_s_comb.png");
    }
    const auto cells = static_cast<std::size_t>(g.cellCount());
    for (std::size_t q = 0; q < t.query_texts.size() && (q + 1) * cells <= t.s_i.size(); ++q) {
      std::vector<float> layer(t.s_i.begin() + static_cast<std::ptrdiff_t>(q * cells),
                               t.s_i.begin() + static_cast<std::ptrdiff_t>((q + 1) * cells));
      const std::string name = p + "_s" + std::to_string(q) + ".png";
      if (writeLayer(dir + "/" + name, layer, g, box)) pictures.push_back(name);
    }
    if (t.found && renderer) {
      sim::SimFrame frame;
      if (renderer->render(sim::cameraPose(t.found_pose, sim::AgentConfig{}), frame)) {
        if (sim::writeFramePngs(frame, rcfg.camera.max_depth_m, dir, p + "_found")) {
          pictures.push_back(p + "_found_rgb.png");
        }
      }
    }
  }
  nlohmann::json summary;
  summary["simulated"] = true;
  summary["seed"] = o.seed;
  summary["method"] = o.method;
  summary["mode"] = "in-process lockstep (simulated time)";
  summary["episode"] = nlohmann::json::parse(eval::episodeToJson(*r));
  nlohmann::json qs = nlohmann::json::array();
  for (const auto& t : trace.targets) qs.push_back(t.query_texts);
  summary["query_sets"] = qs;
  summary["pictures"] = pictures;
  std::ofstream(dir + "/summary.json") << summary.dump(1) << "\n";
  int found = 0;
  for (const auto& t : r->targets) found += t.outcome == eval::TargetOutcome::kSuccess ? 1 : 0;
  std::printf("demo: %d/%zu targets found correctly (", found, r->targets.size());
  for (std::size_t i = 0; i < r->targets.size(); ++i) {
    std::printf("%s%s", i ? ", " : "", eval::targetOutcomeName(r->targets[i].outcome));
  }
  std::printf("), %d agent steps, %.1f s; wrote %s/summary.json and %zu pictures\n", r->total_steps,
              r->wall_s, dir.c_str(), pictures.size());
  return 0;
}

void setupDemo(CLI::App& app) {
  auto opt = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand(
      "demo", "SIMULATION ONLY: one 3-target episode in a generated house, with pictures");
  cmd->add_option("--seed", opt->seed, "House seed");
  cmd->add_option("--out", opt->out_dir, "Output folder");
  cmd->add_flag("--in-process", opt->in_process, "All stages in this process (lockstep)");
  cmd->add_option("--method", opt->method, "divnav | onemap");
  cmd->add_option("--step-budget", opt->step_budget, "Agent steps per target");
  cmd->add_option("--image-px", opt->image_px, "Square camera image size");
  cmd->add_option("--feature-dim", opt->feature_dim, "Embedding dimension");
  cmd->callback([opt] { divnav::cli::setExitCode(runDemo(*opt)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupDemo);
