#include "demo_pictures.hpp"

#include <spdlog/spdlog.h>

#include "divnav/io/map_layer_image.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/sim_image_export.hpp"

namespace divnav::cli {

namespace {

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

}  // namespace

std::vector<std::string> writeDemoPictures(const sim::Scene& scene, const sim::Episode& episode,
                                           const eval::EpisodeTrace& trace, const GridGeometry& g,
                                           int image_px, const std::string& dir) {
  std::vector<std::string> pictures;
  sim::TopDownOptions td;
  td.agent_radius_m = 0.05;
  for (std::size_t i = 0; i < trace.trajectory.size(); i += 4)
    td.agents.push_back(trace.trajectory[i]);
  if (!trace.trajectory.empty()) td.agents.push_back(trace.trajectory.back());
  for (const auto& t : episode.targets) td.highlight_ids.push_back(t.instance_id);
  if (Status s = sim::writeTopDownPng(scene, dir + "/topdown_trajectory.png", td); !s) {
    spdlog::warn("demo: {}", s.toString());
  } else {
    pictures.push_back("topdown_trajectory.png");
  }
  // Crop all maps to the observed part (non-zero S_comb of any target), plus a margin.
  std::vector<std::uint8_t> any(static_cast<std::size_t>(g.cellCount()), 0);
  for (const auto& t : trace.targets) {
    for (std::size_t c = 0; c < t.s_comb.size() && c < any.size(); ++c) {
      any[c] |= t.s_comb[c] != 0.0f ? 1 : 0;
    }
  }
  const io::GridBox box = io::boundingBoxOfMask(any.data(), g.size_x, g.size_y, 5);
  sim::RendererConfig rcfg;
  rcfg.camera.width_px = image_px;
  rcfg.camera.height_px = image_px;
  auto renderer = sim::Renderer::create(scene, rcfg);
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
  return pictures;
}

}  // namespace divnav::cli
