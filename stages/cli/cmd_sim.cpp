// `divnav sim-render`: SIMULATION ONLY. Generates a simulated house from a seed and writes its
// scene file, top-down map and one camera frame (RGB, depth, labels) as PNG for people to look at.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <string>

#include "command_registry.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/episode.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_image_export.hpp"
#include "divnav/sim/sim_random.hpp"

namespace {

struct SimRenderOptions {
  std::uint64_t seed = 1;
  std::string out_dir = "sim-out";
  int width_px = 256;
  int height_px = 256;
  double hfov_deg = 79.0;
  std::uint32_t look_at_id = 0;
  int episodes = 5;
};

int runSimRender(const SimRenderOptions& opt) {
  using namespace divnav::sim;
  auto scene = generateScene(opt.seed);
  if (!scene) {
    spdlog::error("sim-render: {}", scene.status().toString());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) {
    spdlog::error("sim-render: cannot create \"{}\": {}", opt.out_dir, ec.message());
    return 1;
  }
  if (auto s = saveScene(*scene, opt.out_dir + "/scene.json"); !s) {
    spdlog::error("sim-render: {}", s.toString());
    return 1;
  }
  RendererConfig rc;
  rc.camera.width_px = opt.width_px;
  rc.camera.height_px = opt.height_px;
  rc.camera.hfov_deg = opt.hfov_deg;
  auto renderer = Renderer::create(*scene, rc);
  if (!renderer) {
    spdlog::error("sim-render: {}", renderer.status().toString());
    return 1;
  }
  AgentConfig ac;
  Agent agent(*scene, ac);
  EpisodeConfig epc;
  epc.count = opt.episodes;
  epc.seed = opt.seed;
  auto episodes = generateEpisodes(*scene, epc);
  if (!episodes) {
    spdlog::error("sim-render: {}", episodes.status().toString());
    return 1;
  }
  if (auto s = saveEpisodes(*episodes, opt.out_dir + "/episodes.json"); !s) {
    spdlog::error("sim-render: {}", s.toString());
    return 1;
  }
  for (const auto& ep : *episodes) {
    for (const auto& t : ep.targets) {
      spdlog::info("sim-render (SIMULATED): episode {} target #{} [{}]: \"{}\"", ep.id,
                   t.instance_id, instructionKindName(t.kind), t.instruction);
    }
  }
  // Viewpoint: a free pose 1.2-2.5 m from the chosen object (default: the first episode's first
  // target), facing it.
  std::uint32_t target = opt.look_at_id;
  if (target == 0 && !episodes->empty()) target = episodes->front().targets.front().instance_id;
  if (target == 0) {
    for (const auto& inst : scene->instances) {
      if (inst.kind == InstanceKind::kObject) {
        target = inst.id;
        break;
      }
    }
  }
  const Instance* t = scene->findInstance(target);
  AgentPose pose;
  bool placed = false;
  SimRandom rng(deriveSeed(opt.seed, "sim-render-view"));
  SimFrame frame;
  int best_pixels = 0;
  // Among up to 40 free poses that see the target's centre, keep the one where it looks largest.
  for (int attempt = 0, candidates = 0; attempt < 3000 && t != nullptr && candidates < 40;
       ++attempt) {
    const double r = rng.uniform(1.0, 2.5), a = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector3d c = t->bounds.centre();
    AgentPose p{c.x() + r * std::cos(a), c.y() + r * std::sin(a), 0.0};
    p.yaw_rad = std::atan2(c.y() - p.y_m, c.x() - p.x_m);
    if (!agent.isFree(p.x_m, p.y_m)) continue;
    const Eigen::Matrix4d T = cameraPose(p, ac);
    RayHit hit;
    const Eigen::Vector3d o = T.block<3, 1>(0, 3);
    if (!renderer->castRay(o, c - o, 2.0, hit) || hit.instance_id != target) continue;
    ++candidates;
    if (!renderer->render(T, frame).isOk()) continue;
    int pixels = 0;
    for (const auto id : frame.instance_id) pixels += id == target ? 1 : 0;
    if (pixels > best_pixels) {
      best_pixels = pixels;
      pose = p;
      placed = true;
    }
  }
  if (!placed) {
    const auto& room = scene->rooms.front();
    pose = {0.5 * (room.x_min_m + room.x_max_m), 0.5 * (room.y_min_m + room.y_max_m), 0.0};
  }
  if (auto s = renderer->render(cameraPose(pose, ac), frame); !s) {
    spdlog::error("sim-render: {}", s.toString());
    return 1;
  }
  TopDownOptions td;
  td.agents.push_back(pose);
  if (!episodes->empty()) {
    td.agents.push_back(episodes->front().start);
    for (const auto& et : episodes->front().targets) td.highlight_ids.push_back(et.instance_id);
  } else if (t != nullptr) {
    td.highlight_ids.push_back(target);
  }
  if (auto s = writeTopDownPng(*scene, opt.out_dir + "/topdown.png", td); !s) {
    spdlog::error("sim-render: {}", s.toString());
    return 1;
  }
  if (auto s = writeFramePngs(frame, rc.camera.max_depth_m, opt.out_dir, "frame"); !s) {
    spdlog::error("sim-render: {}", s.toString());
    return 1;
  }
  spdlog::info(
      "sim-render (SIMULATED): seed {} -> {} rooms, {} instances; frame at ({:.2f}, {:.2f}, "
      "yaw {:.1f} deg) looking at #{} ({}); wrote {}/scene.json, episodes.json, topdown.png "
      "(episode 0's start and targets marked), frame_*.png",
      opt.seed, scene->rooms.size(), scene->instances.size(), pose.x_m, pose.y_m,
      pose.yaw_rad * 180.0 / M_PI, target, t != nullptr ? t->category : "-", opt.out_dir);
  return 0;
}

void setupSimRender(CLI::App& app) {
  auto opt = std::make_shared<SimRenderOptions>();
  auto* cmd = app.add_subcommand(
      "sim-render",
      "SIMULATION: generate a simulated house from a seed; write scene.json, a top-down map and "
      "one frame's RGB/depth/label PNGs");
  cmd->add_option("--seed", opt->seed, "scene seed")->capture_default_str();
  cmd->add_option("--out", opt->out_dir, "output folder")->capture_default_str();
  cmd->add_option("--width", opt->width_px, "image width, px")->capture_default_str();
  cmd->add_option("--height", opt->height_px, "image height, px")->capture_default_str();
  cmd->add_option("--hfov", opt->hfov_deg, "horizontal field of view, deg")->capture_default_str();
  cmd->add_option("--look-at", opt->look_at_id,
                  "instance id to look at (0 = episode 0's first target)");
  cmd->add_option("--episodes", opt->episodes, "episodes to generate")->capture_default_str();
  cmd->callback([opt] { divnav::cli::setExitCode(runSimRender(*opt)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupSimRender);
