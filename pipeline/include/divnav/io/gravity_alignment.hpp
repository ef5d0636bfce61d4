#pragma once
/// @file gravity_alignment.hpp
/// A z-up map frame M for a dataset whose world frame W is not z-up (slambook2's and ICL-NUIM's
/// worlds are the first camera's frame, roughly y-down or y-up).
///
/// Method (estimateGravityAlignment):
/// 1. Prior up direction: up_W = -mean of the cameras' y axes (column 1 of R_W_C), normalised.
///    Assumption: the cameras are held roughly level (no roll, moderate pitch), so each camera's
///    "down" (+y in C) points roughly along gravity. Every camera must lie within
///    max_camera_tilt_deg of the mean, otherwise the data breaks the assumption and it fails.
/// 2. Back-project every pixel_stride-th depth pixel of every frame into W and take its height
///    h = up_W . p_W.
/// 3. Floor plane: RANSAC (fixed seed) over the points below the floor_candidate_percentile of h,
///    keeping only planes whose normal is within max_plane_tilt_deg of the prior up; the best
///    plane is refined by least squares on its inliers, in an inlier band that shrinks to three
///    times the fit's RMS residual (so wall and furniture points touching the floor band do not
///    tilt it). Its normal becomes up_W, its offset the
///    floor height. Assumption: the floor is visible and is the dominant horizontal surface among
///    the lowest points. If no plane gathers enough inliers, the floor height falls back to the
///    floor_percentile of h along the prior up (floor_from_plane = false).
/// 4. T_M_W = [R | -floor_offset_m * e_z], R the smallest rotation taking up_W to +z. So z_M is
///    the height above the floor; x_M, y_M are W's horizontal axes rotated as little as possible
///    and the map origin is W's origin dropped onto the floor.
/// Not handled: a floor that is not visible (the lowest surface seen becomes "the floor"),
/// stairs / several floor levels, cameras mounted upside down or on their side.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/core/status.hpp"
#include "divnav/io/rgbd_frame.hpp"

namespace divnav::io {

struct GravityAlignmentConfig {
  int pixel_stride = 4;      ///< Use every n-th pixel in u and v.
  double min_depth_m = 0.1;  ///< Depth readings outside [min, max] are ignored.
  double max_depth_m = 8.0;
  double max_camera_tilt_deg = 45.0;  ///< Camera "down" vs the mean, see step 1.
  double floor_candidate_percentile = 20.0;
  int ransac_iterations = 300;
  double ransac_inlier_distance_m = 0.03;
  double max_plane_tilt_deg = 30.0;     ///< Floor normal vs the prior up (walls are at 90).
  std::size_t min_floor_inliers = 500;  ///< Fewer inliers: fall back to the percentile.
  double floor_percentile = 2.0;        ///< Fallback floor height (percentile of h).
  std::uint32_t seed = 1;
};

/// One frame's depth with its intrinsics and pose T_W_C (non-owning).
struct PosedDepthView {
  DepthImageView depth;
  CameraIntrinsics intrinsics;
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();
};

struct GravityAlignment {
  Eigen::Matrix4d T_M_W = Eigen::Matrix4d::Identity();    ///< World W to map M (z up, floor z=0).
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();        ///< Unit up direction in W.
  Eigen::Vector3d prior_up_W = Eigen::Vector3d::UnitZ();  ///< From the poses alone (step 1).
  double floor_offset_m = 0.0;                            ///< up_W . p_W of the floor.
  bool floor_from_plane = false;        ///< true: RANSAC plane; false: percentile fallback.
  std::size_t points_used = 0;          ///< Back-projected points considered.
  std::size_t floor_inliers = 0;        ///< Points within the inlier distance of the floor plane.
  double floor_rms_m = 0.0;             ///< RMS distance of those inliers to the floor.
  double fraction_below_floor = 0.0;    ///< Share of points more than 0.1 m below the floor.
  double max_camera_tilt_deg = 0.0;     ///< Largest angle between a camera's down and -up_W.
  std::vector<double> camera_height_m;  ///< z_M of each camera centre, in input order.
};

/// Estimates T_M_W from posed depth frames (method above). Errors: kInvalidArgument (no frames,
/// bad config, cameras not level, too few valid depth points), kSizeMismatch (depth size differs
/// from its intrinsics), plus the checks of validateRigidTransform. Thread safe.
Expected<GravityAlignment> estimateGravityAlignment(std::span<const PosedDepthView> frames,
                                                    const GravityAlignmentConfig& config = {});

/// Same, on frames read with RgbdSequence.
Expected<GravityAlignment> estimateGravityAlignment(std::span<const RgbdFrameData> frames,
                                                    const GravityAlignmentConfig& config = {});

}  // namespace divnav::io
