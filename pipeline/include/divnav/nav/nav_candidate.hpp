#pragma once
/// @file nav_candidate.hpp
/// A navigation candidate: a goal cell proposed by the frontier or the cluster extractor, with the
/// score the greedy selection compares (S_comb + 1, so scores are non-negative).

#include <cstdint>

#include "divnav/map/grid_geometry.hpp"

namespace divnav::nav {

enum class CandidateSource : std::uint8_t {
  kFrontier,  ///< Midpoint of a segment of the E / (O - E) boundary.
  kCluster,   ///< Centre of a high-S_comb region inside E - C.
};

/// Name for logs ("frontier", "cluster").
const char* candidateSourceName(CandidateSource source) noexcept;

struct NavCandidate {
  CandidateSource source = CandidateSource::kFrontier;
  CellIndex cell;      ///< Goal cell.
  double x_m = 0.0;    ///< World x of the goal (the goal cell's centre for frontiers).
  double y_m = 0.0;    ///< World y of the goal.
  float score = 0.0f;  ///< S_comb + score offset (1 by default).
  int size_cells = 0;  ///< Cells in the frontier segment or the cluster region.
};

}  // namespace divnav::nav
