#pragma once
/// @file cell_measurements.hpp
/// One frame's measurement of the map: for each touched cell, the weighted mean feature F_new, its
/// precision c_new (the cell's mean pixel weight, blurred) and an obstacle observation. Sparse:
/// only the touched cells. Output of FeatureIntegrator, input of BeliefMap::integrate, a DDS
/// payload.

#include <cstdint>
#include <vector>

namespace divnav {

struct CellMeasurements {
  int feature_dim = 0;
  std::vector<std::int32_t> cell_index;  ///< Linear cell indices (GridGeometry::linear), unique.
  std::vector<float> precision;          ///< c_new >= 0 per cell.
  std::vector<float> features;           ///< size() x feature_dim, row-major: F_new per cell.
  std::vector<float> obstacle;           ///< o_new in {0, 1} per cell.
  std::vector<float> obstacle_weight;    ///< Weight of o_new (0 = no obstacle observation here).
  double camera_x_m = 0.0;               ///< Camera position the frame was taken from.
  double camera_y_m = 0.0;

  std::size_t size() const noexcept { return cell_index.size(); }
  /// Empties the arrays without releasing their memory (steady state: no allocation).
  void clear() noexcept {
    cell_index.clear();
    precision.clear();
    features.clear();
    obstacle.clear();
    obstacle_weight.clear();
  }
};

}  // namespace divnav
