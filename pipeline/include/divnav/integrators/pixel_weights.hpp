#pragma once
/// @file pixel_weights.hpp
/// Per-pixel confidence weights of a depth image (OneMap): depth is min-pooled, its metric gradient
/// max-pooled, and s = (1 - tanh(gradient_factor * g)) * exp(-((d_opt - d) / f_opt)^2 / 3).

#include <opencv2/core/mat.hpp>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/integrators/integration_config.hpp"
#include "divnav/integrators/sliding_window_extremum.hpp"

namespace divnav {

/// True if d is a usable reading: finite, > 0 and <= max_depth_m.
inline bool isValidDepth(float d, double max_depth_m) noexcept {
  return d > 0.0f && d <= max_depth_m;  // false for NaN and +inf
}

/// Scratch images reused across frames (no allocation once sized).
struct PixelWeightScratch {
  cv::Mat cleaned;   ///< Depth with NaN/0/negative as 0, +inf kept.
  cv::Mat pooled;    ///< Min-pooled depth.
  cv::Mat gradient;  ///< |grad| of the pooled depth, metric units.
  cv::Mat gradient_pooled;
  SlidingWindowScratch window;
};

/// Computes s for every pixel into `weights` (size W*H, row-major); invalid pixels get 0.
/// Depth handling before pooling, as OneMap's evaluation code (KTH-RPL/OneMap branch eval/s_eval):
/// NaN, 0 and negative -> 0 (they pull the min-pool to 0, so pixels next to holes get a high
/// gradient and a low weight); +inf (no return) stays in: where the min-pool is still +inf (a
/// window with nothing but +inf) the gradient of its neighbours is inf or NaN, and every pixel
/// whose max-pool window holds such a gradient gets weight 0 (OneMap: score 0 or NaN, dropped).
/// (OneMap's main branch replaced +inf by the frame's largest depth; its evaluation setup left it.)
/// Gradient: central differences inside, one-sided at the borders, divided by fx/W and fy/H.
/// @pre depth and intrinsics validated and of the same size.
void computePixelWeights(const DepthImageView& depth, const CameraIntrinsics& intrinsics,
                         const IntegrationConfig& config, PixelWeightScratch& scratch,
                         std::vector<float>& weights);

/// Plain-loop reference of computePixelWeights (same results, bit for bit), for tests.
void computePixelWeightsReference(const DepthImageView& depth, const CameraIntrinsics& intrinsics,
                                  const IntegrationConfig& config, std::vector<float>& weights);

}  // namespace divnav
