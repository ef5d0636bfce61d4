#include "divnav/perception/colour_patch_encoder.hpp"

#include <cmath>
#include <string>

#include "divnav/core/hash_uniform.hpp"

namespace divnav {
ColourPatchEncoder::ColourPatchEncoder(int grid_rows, int grid_cols, int dim, std::uint64_t seed)
    : rows_(grid_rows), cols_(grid_cols), dim_(dim) {
  projection_.resize(static_cast<std::size_t>(dim_) * kStatistics);
  for (std::size_t i = 0; i < projection_.size(); ++i)
    projection_[i] = hashUniform(seed * 1000003 + i);
  stats_.resize(kStatistics);
}

Status ColourPatchEncoder::encode(const EncoderInput& input, PatchGrid& out) {
  const RgbImageView& img = input.rgb;
  if (img.rgb == nullptr || img.width_px < cols_ || img.height_px < rows_) {
    return {ErrorCode::kInvalidArgument, "colour patch encoder needs an RGB image of at least " +
                                             std::to_string(cols_) + "x" + std::to_string(rows_) +
                                             " pixels"};
  }
  out.grid_rows = rows_;
  out.grid_cols = cols_;
  out.dim = dim_;
  out.data.resize(static_cast<std::size_t>(rows_) * cols_ * dim_);
  const int w = img.width_px;
  const int h = img.height_px;
  auto grey = [&](int u, int v) {
    const std::uint8_t* p = img.rgb + (static_cast<std::size_t>(v) * w + u) * 3;
    return (0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]) / 255.0f;
  };
  for (int r = 0; r < rows_; ++r) {
    const int v0 = r * h / rows_, v1 = (r + 1) * h / rows_;
    for (int c = 0; c < cols_; ++c) {
      const int u0 = c * w / cols_, u1 = (c + 1) * w / cols_;
      double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0}, grad = 0;
      int n = 0;
      for (int v = v0; v < v1; ++v) {
        for (int u = u0; u < u1; ++u) {
          const std::uint8_t* p = img.rgb + (static_cast<std::size_t>(v) * w + u) * 3;
          for (int ch = 0; ch < 3; ++ch) {
            const double x = p[ch] / 255.0;
            sum[ch] += x;
            sq[ch] += x * x;
          }
          if (u + 1 < w && v + 1 < h) {
            grad += std::abs(grey(u + 1, v) - grey(u, v)) + std::abs(grey(u, v + 1) - grey(u, v));
          }
          ++n;
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        const double mean = sum[ch] / n;
        stats_[ch] = static_cast<float>(mean - 0.5);
        stats_[3 + ch] = static_cast<float>(std::sqrt(std::max(0.0, sq[ch] / n - mean * mean)));
      }
      stats_[6] = static_cast<float>(grad / n);
      stats_[7] = static_cast<float>((sum[0] + sum[1] + sum[2]) / (3.0 * n) - 0.5);
      stats_[8] = 0.25f;  // constant term: keeps every embedding away from zero norm
      float* e = out.data.data() + (static_cast<std::size_t>(r) * cols_ + c) * dim_;
      double norm2 = 0.0;
      for (int k = 0; k < dim_; ++k) {
        float acc = 0.0f;
        for (int s = 0; s < kStatistics; ++s) acc += projection_[k * kStatistics + s] * stats_[s];
        e[k] = acc;
        norm2 += static_cast<double>(acc) * acc;
      }
      const float inv = static_cast<float>(1.0 / std::sqrt(norm2));
      for (int k = 0; k < dim_; ++k) e[k] *= inv;
    }
  }
  return Status::ok();
}

}  // namespace divnav
