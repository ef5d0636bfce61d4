#pragma once
/// @file pose_consistency.hpp
/// A check that two frames' depth images and poses agree: the depth of frame A, moved into
/// frame B by the poses, should predict the depth B measured.

#include <cstddef>

#include "divnav/core/status.hpp"
#include "divnav/io/rgbd_frame.hpp"

namespace divnav::io {

struct PoseConsistencyConfig {
  int pixel_stride = 2;      ///< Use every n-th pixel of frame A in u and v.
  double min_depth_m = 0.1;  ///< Readings outside [min, max] are ignored in both frames.
  double max_depth_m = 10.0;
  /// Pairs with |z_pred - z_obs| above this are counted as occluded / disoccluded, not as
  /// overlap (they are excluded from the median): a point of A hidden behind something in B.
  double max_residual_m = 1.0;
};

struct PoseConsistency {
  std::size_t points_tested = 0;       ///< Valid depth pixels of A considered.
  std::size_t overlap = 0;             ///< Of those, reprojected inside B onto a valid reading.
  std::size_t occluded = 0;            ///< Overlap pairs with residual above max_residual_m.
  double median_abs_residual_m = 0.0;  ///< Median |z_pred - z_obs| over overlap - occluded.
};

/// For every pixel_stride-th valid pixel of A: back-project with A's intrinsics, map to world by
/// a.T_W_C, into B by inverse(b.T_W_C), project with B's intrinsics (nearest pixel) and compare
/// the predicted depth z_pred with B's reading z_obs. kInvalidArgument on bad config or when no
/// pair overlaps; kSizeMismatch if an image size differs from its intrinsics. Thread safe.
Expected<PoseConsistency> checkPoseConsistency(const RgbdFrameData& a, const RgbdFrameData& b,
                                               const PoseConsistencyConfig& config = {});

}  // namespace divnav::io
