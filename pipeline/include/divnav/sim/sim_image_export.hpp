#pragma once
/// @file sim_image_export.hpp
/// SIMULATION ONLY. Pictures for people: a top-down map of a simulated scene (rooms, walls,
/// doorways, furniture, objects, labels) and a frame's RGB, false-colour depth and label images,
/// written as PNG. Every picture carries a "SIMULATED" caption.

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/sim_frame.hpp"

namespace divnav::sim {

struct TopDownOptions {
  double pixels_per_m = 60.0;
  bool label_objects = true;  ///< Write small objects' categories next to them.
  bool label_furniture = true;
  std::vector<AgentPose> agents;             ///< Drawn as a disc with a heading line.
  std::vector<std::uint32_t> highlight_ids;  ///< Drawn with a thick magenta outline.
  double agent_radius_m = 0.2;
};

/// Writes the top-down map to `path` (PNG). kIo if it cannot be written.
Status writeTopDownPng(const Scene& scene, const std::string& path, const TopDownOptions& options);

/// Writes <dir>/<prefix>_rgb.png, _depth.png (turbo false colour from 0 to the frame's farthest
/// reading, at most max_depth_m, stated in the caption; black = no reading) and _labels.png (a
/// distinct colour per instance id). kIo if a file cannot be written.
Status writeFramePngs(const SimFrame& frame, double max_depth_m, const std::string& dir,
                      const std::string& prefix);

}  // namespace divnav::sim
