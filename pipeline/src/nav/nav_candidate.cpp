#include "divnav/nav/nav_candidate.hpp"

#include <cmath>
#include <numbers>

#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {

const char* candidateSourceName(CandidateSource source) noexcept {
  switch (source) {
    case CandidateSource::kFrontier:
      return "frontier";
    case CandidateSource::kCluster:
      return "cluster";
  }
  return "unknown";
}

double wrapAngleRad(double angle_rad) noexcept {
  if (!std::isfinite(angle_rad)) return angle_rad;
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace divnav::nav
