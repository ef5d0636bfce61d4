#pragma once
/// @file geodesic.hpp
/// SIMULATION ONLY (evaluation). Geodesic shortest path lengths in a simulated scene, for SPL:
/// 8-connected Dijkstra over a grid of cells where the agent's disc is free (sim::ObstacleMap).

#include <cstdint>
#include <vector>

#include "divnav/sim/agent.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::eval {

class GeodesicField {
 public:
  /// Free-space grid of the scene at `cell_m` for an agent of the config's radius.
  GeodesicField(const sim::Scene& scene, const sim::AgentConfig& agent, double cell_m = 0.1);
  /// Length of the shortest free path from (x, y) to any free cell whose centre is within
  /// `radius_m` of the instance's footprint (xy box); -1 if unreachable or unknown.
  double shortestToInstance(double x_m, double y_m, std::uint32_t instance_id,
                            double radius_m) const;
  /// Distance from a point to the instance's footprint (xy), -1 for an unknown instance.
  static double footprintDistance(const sim::Scene& scene, std::uint32_t instance_id, double x_m,
                                  double y_m);

 private:
  int cellOf(double x_m, double y_m) const;
  const sim::Scene* scene_;
  double cell_m_;
  double x0_ = 0.0, y0_ = 0.0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> free_;
};

}  // namespace divnav::eval
