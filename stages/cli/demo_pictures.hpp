#pragma once
// The pictures of `divnav demo` (both modes): the top-down map with the trajectory, S_i and
// S_comb per target (cropped to the observed part of the map), and the camera frame at each FOUND.
#include <string>
#include <vector>

#include "divnav/eval/episode_runner.hpp"
#include "divnav/map/map_config.hpp"

namespace divnav::cli {

/// Writes the pictures of one demo episode into `dir`; returns the file names written (failures
/// are logged and skipped).
std::vector<std::string> writeDemoPictures(const sim::Scene& scene, const sim::Episode& episode,
                                           const eval::EpisodeTrace& trace, const GridGeometry& g,
                                           int image_px, const std::string& dir);

}  // namespace divnav::cli
