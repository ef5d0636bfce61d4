#include "divnav/io/gravity_alignment.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "divnav/core/rigid_pose.hpp"

namespace divnav::io {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr std::size_t kMinPoints = 100;
constexpr double kBelowFloorMargin_m = 0.1;
constexpr int kRefineRounds = 8;
constexpr double kMinRefineBand_m = 1e-3;

/// The p-th percentile (0..100) of `values` (nearest rank; the vector is reordered).
double percentile(std::vector<double>* values, double p) {
  const std::size_t n = values->size();
  const std::size_t k = std::min(
      n - 1, static_cast<std::size_t>(std::floor(p / 100.0 * static_cast<double>(n - 1) + 0.5)));
  std::nth_element(values->begin(), values->begin() + static_cast<std::ptrdiff_t>(k),
                   values->end());
  return (*values)[k];
}

Status checkConfig(const GravityAlignmentConfig& c) {
  const bool ok = c.pixel_stride >= 1 && c.min_depth_m >= 0.0 && c.max_depth_m > c.min_depth_m &&
                  c.max_camera_tilt_deg > 0.0 && c.max_camera_tilt_deg < 90.0 &&
                  c.floor_candidate_percentile > 0.0 && c.floor_candidate_percentile <= 100.0 &&
                  c.ransac_iterations >= 0 && c.ransac_inlier_distance_m > 0.0 &&
                  c.max_plane_tilt_deg > 0.0 && c.max_plane_tilt_deg < 90.0 &&
                  c.floor_percentile >= 0.0 && c.floor_percentile <= 100.0;
  if (ok) return Status::ok();
  return {ErrorCode::kInvalidArgument,
          "GravityAlignmentConfig out of range (stride >= 1, 0 <= min_depth < max_depth, tilts in "
          "(0, 90) deg, percentiles in [0, 100], inlier distance > 0)"};
}

struct Plane {
  Eigen::Vector3d normal;
  double offset = 0.0;  ///< normal . p = offset on the plane.
};

/// Least-squares plane through `points` (normal = smallest principal axis), oriented along `up`.
Plane fitPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& up) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - centroid;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  Eigen::Vector3d normal = solver.eigenvectors().col(0);  // eigenvalues ascending
  if (normal.dot(up) < 0.0) normal = -normal;
  return {normal, normal.dot(centroid)};
}

/// The smallest rotation R with R * a = +z, for a unit vector a (Rodrigues' formula; a rotation
/// by pi about x when a = -z).
Eigen::Matrix3d rotationTakingToZ(const Eigen::Vector3d& a) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const double c = a.dot(z);
  if (c < -1.0 + 1e-12) return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Eigen::Vector3d v = a.cross(z);
  Eigen::Matrix3d vx;
  vx << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return Eigen::Matrix3d::Identity() + vx + vx * vx / (1.0 + c);
}

}  // namespace

Expected<GravityAlignment> estimateGravityAlignment(std::span<const PosedDepthView> frames,
                                                    const GravityAlignmentConfig& config) {
  if (Status s = checkConfig(config); !s) return s;
  if (frames.empty()) {
    return Status{ErrorCode::kInvalidArgument, "estimateGravityAlignment needs at least one frame"};
  }
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const PosedDepthView& fr = frames[f];
    const std::string which = "gravity alignment frame " + std::to_string(f) + ": ";
    if (Status s = validateRigidTransform(fr.T_W_C); !s)
      return Status{s.code(), which + s.message()};
    if (Status s = fr.intrinsics.validate(); !s) return Status{s.code(), which + s.message()};
    if (fr.depth.depth_m == nullptr || fr.depth.width_px != fr.intrinsics.width_px ||
        fr.depth.height_px != fr.intrinsics.height_px) {
      return Status{ErrorCode::kSizeMismatch,
                    which + "depth image is " + std::to_string(fr.depth.width_px) + "x" +
                        std::to_string(fr.depth.height_px) + " (or null) but the intrinsics are " +
                        std::to_string(fr.intrinsics.width_px) + "x" +
                        std::to_string(fr.intrinsics.height_px)};
    }
  }

  GravityAlignment out;
  // Step 1: prior up from the camera y axes.
  Eigen::Vector3d down_sum = Eigen::Vector3d::Zero();
  for (const PosedDepthView& fr : frames) down_sum += fr.T_W_C.block<3, 1>(0, 1);
  if (down_sum.norm() < 1e-6 * static_cast<double>(frames.size())) {
    return Status{ErrorCode::kInvalidArgument,
                  "the cameras' down axes cancel out: the cameras are not held level, so gravity "
                  "cannot be taken from the poses"};
  }
  const Eigen::Vector3d prior_up = -down_sum.normalized();
  out.prior_up_W = prior_up;
  const double cos_max_camera_tilt = std::cos(config.max_camera_tilt_deg * kDegToRad);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Eigen::Vector3d down = frames[f].T_W_C.block<3, 1>(0, 1);
    if (-down.dot(prior_up) < cos_max_camera_tilt) {
      const double tilt_deg = std::acos(std::clamp(-down.dot(prior_up), -1.0, 1.0)) / kDegToRad;
      return Status{ErrorCode::kInvalidArgument,
                    "camera " + std::to_string(f) + " is tilted " + std::to_string(tilt_deg) +
                        " deg from the mean up direction (limit " +
                        std::to_string(config.max_camera_tilt_deg) +
                        "); the method assumes cameras held roughly level"};
    }
  }

  // Step 2: back-project.
  std::vector<Eigen::Vector3d> points_W;
  for (const PosedDepthView& fr : frames) {
    const Eigen::Matrix3d R = fr.T_W_C.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = fr.T_W_C.block<3, 1>(0, 3);
    const CameraIntrinsics& k = fr.intrinsics;
    for (int v = 0; v < fr.depth.height_px; v += config.pixel_stride) {
      for (int u = 0; u < fr.depth.width_px; u += config.pixel_stride) {
        const double z = fr.depth.at(u, v);
        if (!std::isfinite(z) || z < config.min_depth_m || z > config.max_depth_m) continue;
        const Eigen::Vector3d p_C((u - k.cx_px) * z / k.fx_px, (v - k.cy_px) * z / k.fy_px, z);
        points_W.push_back(R * p_C + t);
      }
    }
  }
  out.points_used = points_W.size();
  if (points_W.size() < kMinPoints) {
    return Status{ErrorCode::kInvalidArgument, "only " + std::to_string(points_W.size()) +
                                                   " depth readings in [" +
                                                   std::to_string(config.min_depth_m) + ", " +
                                                   std::to_string(config.max_depth_m) +
                                                   "] m were found; the floor cannot be estimated"};
  }
  std::vector<double> heights(points_W.size());
  for (std::size_t i = 0; i < points_W.size(); ++i) heights[i] = prior_up.dot(points_W[i]);

  // Step 3: RANSAC floor plane among the lowest points.
  std::vector<double> sorted = heights;
  const double candidate_limit = percentile(&sorted, config.floor_candidate_percentile);
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < heights.size(); ++i) {
    if (heights[i] <= candidate_limit) candidates.push_back(i);
  }
  const double cos_max_plane_tilt = std::cos(config.max_plane_tilt_deg * kDegToRad);
  std::mt19937 rng(config.seed);
  std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
  std::size_t best_count = 0;
  Plane best{prior_up, 0.0};
  for (int it = 0; it < config.ransac_iterations && candidates.size() >= 3; ++it) {
    const Eigen::Vector3d& a = points_W[candidates[pick(rng)]];
    const Eigen::Vector3d& b = points_W[candidates[pick(rng)]];
    const Eigen::Vector3d& c = points_W[candidates[pick(rng)]];
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double norm = n.norm();
    if (norm < 1e-9) continue;
    n /= norm;
    if (n.dot(prior_up) < 0.0) n = -n;
    if (n.dot(prior_up) < cos_max_plane_tilt) continue;
    const double d = n.dot(a);
    std::size_t count = 0;
    for (std::size_t i : candidates) {
      if (std::abs(n.dot(points_W[i]) - d) < config.ransac_inlier_distance_m) ++count;
    }
    if (count > best_count) {
      best_count = count;
      best = {n, d};
    }
  }

  // Least-squares refinement. The inlier band starts at the RANSAC distance and shrinks to three
  // times the RMS residual of the previous fit (not below kMinRefineBand_m): points of walls,
  // skirting and furniture legs that touch the floor band then stop biasing the normal.
  bool plane_ok = best_count >= config.min_floor_inliers;
  std::vector<Eigen::Vector3d> inliers;
  double band_m = config.ransac_inlier_distance_m;
  for (int round = 0; plane_ok && round < kRefineRounds; ++round) {
    inliers.clear();
    for (const auto& p : points_W) {
      if (std::abs(best.normal.dot(p) - best.offset) < band_m) inliers.push_back(p);
    }
    if (inliers.size() < config.min_floor_inliers) {
      plane_ok = round > 0;  // keep the previous round's fit if this band got too thin
      break;
    }
    const Plane refined = fitPlane(inliers, prior_up);
    if (refined.normal.dot(prior_up) < cos_max_plane_tilt) {
      plane_ok = false;
      break;
    }
    best = refined;
    double sum2 = 0.0;
    for (const auto& p : inliers) {
      const double dist = best.normal.dot(p) - best.offset;
      sum2 += dist * dist;
    }
    const double rms = std::sqrt(sum2 / static_cast<double>(inliers.size()));
    band_m = std::clamp(3.0 * rms, kMinRefineBand_m, config.ransac_inlier_distance_m);
  }

  if (plane_ok) {
    out.floor_from_plane = true;
    out.up_W = best.normal;
    out.floor_offset_m = best.offset;
    double sum2 = 0.0;
    std::size_t count = 0;
    for (const auto& p : points_W) {
      const double dist = best.normal.dot(p) - best.offset;
      if (std::abs(dist) < config.ransac_inlier_distance_m) {
        sum2 += dist * dist;
        ++count;
      }
    }
    out.floor_inliers = count;
    out.floor_rms_m = count > 0 ? std::sqrt(sum2 / static_cast<double>(count)) : 0.0;
  } else {
    out.floor_from_plane = false;
    out.up_W = prior_up;
    std::vector<double> all = heights;
    out.floor_offset_m = percentile(&all, config.floor_percentile);
    out.floor_inliers = 0;
    out.floor_rms_m = 0.0;
  }

  // Step 4: the map frame.
  const Eigen::Matrix3d R_M_W = rotationTakingToZ(out.up_W);
  out.T_M_W = Eigen::Matrix4d::Identity();
  out.T_M_W.topLeftCorner<3, 3>() = R_M_W;
  out.T_M_W(2, 3) = -out.floor_offset_m;

  std::size_t below = 0;
  for (const auto& p : points_W) {
    if (out.up_W.dot(p) - out.floor_offset_m < -kBelowFloorMargin_m) ++below;
  }
  out.fraction_below_floor = static_cast<double>(below) / static_cast<double>(points_W.size());
  out.camera_height_m.reserve(frames.size());
  for (const PosedDepthView& fr : frames) {
    out.camera_height_m.push_back(out.up_W.dot(fr.T_W_C.block<3, 1>(0, 3)) - out.floor_offset_m);
    const double c = -fr.T_W_C.block<3, 1>(0, 1).dot(out.up_W);
    out.max_camera_tilt_deg =
        std::max(out.max_camera_tilt_deg, std::acos(std::clamp(c, -1.0, 1.0)) / kDegToRad);
  }
  return out;
}

Expected<GravityAlignment> estimateGravityAlignment(std::span<const RgbdFrameData> frames,
                                                    const GravityAlignmentConfig& config) {
  std::vector<PosedDepthView> views;
  views.reserve(frames.size());
  for (const RgbdFrameData& f : frames) views.push_back({f.depthView(), f.intrinsics, f.T_W_C});
  return estimateGravityAlignment(std::span<const PosedDepthView>(views), config);
}

}  // namespace divnav::io
