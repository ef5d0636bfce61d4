#include "divnav/integrators/pixel_weights.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace divnav {
namespace {

/// Depth as OneMap's pooling sees it: NaN, 0 and negative -> 0; +inf stays +inf.
inline float cleanDepth(float d) {
  if (!(d > 0.0f)) return 0.0f;  // NaN, 0, negative
  return d;
}

/// torch.gradient along one axis: central inside, one-sided at the ends.
inline float gradientAt(const float* row_or_col, int i, int n, int stride) {
  if (n < 2) return 0.0f;
  if (i == 0) return row_or_col[stride] - row_or_col[0];
  if (i == n - 1)
    return row_or_col[static_cast<std::ptrdiff_t>(i) * stride] -
           row_or_col[static_cast<std::ptrdiff_t>(i - 1) * stride];
  return (row_or_col[static_cast<std::ptrdiff_t>(i + 1) * stride] -
          row_or_col[static_cast<std::ptrdiff_t>(i - 1) * stride]) /
         2.0f;
}

inline float pixelWeight(float d, float g, const IntegrationConfig& c) {
  const float gf = static_cast<float>(c.gradient_factor);
  const float d_opt = static_cast<float>(c.optimal_distance_m);
  const float f_opt = static_cast<float>(c.optimal_factor_m);
  const float r = (d_opt - d) / f_opt;
  // 1 - tanh(x) = 2 / (exp(2x) + 1): two expf calls instead of tanhf + expf.
  return 2.0f / (std::exp(2.0f * gf * g) + 1.0f) * std::exp(-(r * r) / 3.0f);
}

void gradientMagnitude(const float* pooled, int width, int height, float scale_x, float scale_y,
                       float* out) {
  for (int v = 0; v < height; ++v) {
    const float* row = pooled + static_cast<std::size_t>(v) * width;
    for (int u = 0; u < width; ++u) {
      const float dx = gradientAt(row, u, width, 1) / scale_x;
      const float dy = gradientAt(pooled + u, v, height, width) / scale_y;
      const float g = std::sqrt(dx * dx + dy * dy);
      // Next to a +inf region the difference is inf (or NaN for inf - inf): OneMap's score is then
      // 0 or NaN, i.e. the pixel is dropped. +inf does that through the max-pool and the weight.
      out[static_cast<std::size_t>(v) * width + u] =
          std::isnan(g) ? std::numeric_limits<float>::infinity() : g;
    }
  }
}

}  // namespace

void computePixelWeights(const DepthImageView& depth, const CameraIntrinsics& intrinsics,
                         const IntegrationConfig& config, PixelWeightScratch& scratch,
                         std::vector<float>& weights) {
  const int w = depth.width_px;
  const int h = depth.height_px;
  scratch.cleaned.create(h, w, CV_32F);
  for (int v = 0; v < h; ++v) {
    float* dst = scratch.cleaned.ptr<float>(v);
    const float* src = depth.depth_m + static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) dst[u] = cleanDepth(src[u]);
  }
  const int k = config.pool_window_px;
  scratch.pooled.create(h, w, CV_32F);
  slidingWindowExtremum(scratch.cleaned.ptr<float>(0), w, h, k, Extremum::kMin, scratch.window,
                        scratch.pooled.ptr<float>(0));
  scratch.gradient.create(h, w, CV_32F);
  const float scale_x = static_cast<float>(intrinsics.fx_px / w);
  const float scale_y = static_cast<float>(intrinsics.fy_px / h);
  gradientMagnitude(scratch.pooled.ptr<float>(0), w, h, scale_x, scale_y,
                    scratch.gradient.ptr<float>(0));
  scratch.gradient_pooled.create(h, w, CV_32F);
  slidingWindowExtremum(scratch.gradient.ptr<float>(0), w, h, k, Extremum::kMax, scratch.window,
                        scratch.gradient_pooled.ptr<float>(0));

  weights.resize(depth.pixelCount());
  for (int v = 0; v < h; ++v) {
    const float* g = scratch.gradient_pooled.ptr<float>(v);
    const float* src = depth.depth_m + static_cast<std::size_t>(v) * w;
    float* out = weights.data() + static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) {
      out[u] = isValidDepth(src[u], config.max_depth_m) && std::isfinite(g[u])
                   ? pixelWeight(src[u], g[u], config)
                   : 0.0f;
    }
  }
}

void computePixelWeightsReference(const DepthImageView& depth, const CameraIntrinsics& intrinsics,
                                  const IntegrationConfig& config, std::vector<float>& weights) {
  const int w = depth.width_px;
  const int h = depth.height_px;
  const std::size_t n = depth.pixelCount();
  std::vector<float> cleaned(n), pooled(n), grad(n), grad_pooled(n);
  for (std::size_t i = 0; i < n; ++i) cleaned[i] = cleanDepth(depth.depth_m[i]);
  slidingWindowExtremumReference(cleaned.data(), w, h, config.pool_window_px, Extremum::kMin,
                                 pooled.data());
  gradientMagnitude(pooled.data(), w, h, static_cast<float>(intrinsics.fx_px / w),
                    static_cast<float>(intrinsics.fy_px / h), grad.data());
  slidingWindowExtremumReference(grad.data(), w, h, config.pool_window_px, Extremum::kMax,
                                 grad_pooled.data());
  weights.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = depth.depth_m[i];
    weights[i] = isValidDepth(d, config.max_depth_m) && std::isfinite(grad_pooled[i])
                     ? pixelWeight(d, grad_pooled[i], config)
                     : 0.0f;
  }
}

}  // namespace divnav
