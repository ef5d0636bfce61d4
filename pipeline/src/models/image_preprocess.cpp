#include "divnav/models/image_preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace divnav::models {
namespace {

/// Scaled size of a side: round(side * scale), at least 1.
int scaledSide(int side, double scale) noexcept {
  return std::max(1, static_cast<int>(std::lround(side * scale)));
}

/// One axis of the bilinear sampling: for input index x, the two source indices and the weight
/// of the second. `inside` is false in the letterbox padding.
struct AxisSample {
  int i0 = 0;
  int i1 = 0;
  float w1 = 0.0f;
  bool inside = true;
};

/// Input index x of an axis with `offset` = pad (pixels of input before the scaled image, negative
/// when cropped), `scaled` the scaled image's size, `src` the image's, `ratio` = src / scaled.
AxisSample sampleAxis(int x, int offset, int scaled, int src, double ratio) noexcept {
  AxisSample a;
  const int xs = x - offset;  // index in the scaled image
  if (xs < 0 || xs >= scaled) {
    a.inside = false;
    return a;
  }
  // Half-pixel centres: scaled pixel xs has its centre at source (xs + 0.5) * src / scaled - 0.5.
  const double s = std::clamp((xs + 0.5) * ratio - 0.5, 0.0, static_cast<double>(src - 1));
  a.i0 = static_cast<int>(s);  // s >= 0: truncation is floor
  a.i1 = std::min(a.i0 + 1, src - 1);
  a.w1 = static_cast<float>(s - a.i0);
  return a;
}

bool finite3(const std::array<float, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

/// Pixel offsets of the resize: the scaled image size and where its top-left input pixel is.
struct Layout {
  int scaled_w = 0;
  int scaled_h = 0;
  int offset_x = 0;  ///< Input column of the scaled image's column 0 (pad; negative if cropped).
  int offset_y = 0;
};

Layout computeLayout(int w, int h, const ImagePreprocessing& c) noexcept {
  Layout l;
  const double sx = static_cast<double>(c.input_width_px) / w;
  const double sy = static_cast<double>(c.input_height_px) / h;
  switch (c.resize) {
    case ResizeMode::kStretch:
      l.scaled_w = c.input_width_px;
      l.scaled_h = c.input_height_px;
      break;
    case ResizeMode::kLetterbox: {
      const double s = std::min(sx, sy);
      l.scaled_w = std::min(c.input_width_px, scaledSide(w, s));
      l.scaled_h = std::min(c.input_height_px, scaledSide(h, s));
      l.offset_x = (c.input_width_px - l.scaled_w) / 2;
      l.offset_y = (c.input_height_px - l.scaled_h) / 2;
      break;
    }
    case ResizeMode::kCenterCrop: {
      const double s = std::max(sx, sy);
      l.scaled_w = std::max(c.input_width_px, scaledSide(w, s));
      l.scaled_h = std::max(c.input_height_px, scaledSide(h, s));
      l.offset_x = -((l.scaled_w - c.input_width_px) / 2);
      l.offset_y = -((l.scaled_h - c.input_height_px) / 2);
      break;
    }
  }
  return l;
}

}  // namespace

const char* toString(ResizeMode mode) noexcept {
  switch (mode) {
    case ResizeMode::kStretch:
      return "stretch";
    case ResizeMode::kLetterbox:
      return "letterbox";
    case ResizeMode::kCenterCrop:
      return "center_crop";
  }
  return "?";
}

Expected<ResizeMode> parseResizeMode(std::string_view name) {
  if (name == "stretch") return ResizeMode::kStretch;
  if (name == "letterbox") return ResizeMode::kLetterbox;
  if (name == "center_crop") return ResizeMode::kCenterCrop;
  return Status{ErrorCode::kParse, "resize mode '" + std::string(name) +
                                       "' is not one of stretch, letterbox, center_crop"};
}

Status ImagePreprocessing::validate() const {
  auto bad = [](const std::string& what) { return Status{ErrorCode::kInvalidArgument, what}; };
  if (input_width_px <= 0 || input_height_px <= 0 || input_width_px > kMaxInputSidePx ||
      input_height_px > kMaxInputSidePx) {
    return bad("input size " + std::to_string(input_width_px) + "x" +
               std::to_string(input_height_px) + " must be 1.." + std::to_string(kMaxInputSidePx) +
               " pixels per side");
  }
  if (!std::isfinite(scale) || scale == 0.0f) {
    return bad("scale must be finite and non-zero (e.g. 0.00392157 = 1/255)");
  }
  if (!finite3(mean)) return bad("mean must be three finite numbers");
  if (!finite3(std) || std[0] <= 0.0f || std[1] <= 0.0f || std[2] <= 0.0f) {
    return bad("std must be three finite numbers > 0");
  }
  if (pad_value < 0 || pad_value > 255) {
    return bad("pad value " + std::to_string(pad_value) + " must be 0..255");
  }
  return Status::ok();
}

InputTransform computeInputTransform(int width_px, int height_px,
                                     const ImagePreprocessing& config) noexcept {
  InputTransform t;
  if (width_px <= 0 || height_px <= 0) return t;
  const Layout l = computeLayout(width_px, height_px, config);
  t.scale_x = static_cast<float>(static_cast<double>(l.scaled_w) / width_px);
  t.scale_y = static_cast<float>(static_cast<double>(l.scaled_h) / height_px);
  t.pad_x_px = static_cast<float>(l.offset_x);
  t.pad_y_px = static_cast<float>(l.offset_y);
  return t;
}

Status preprocessImage(const RgbImageView& image, const ImagePreprocessing& config,
                       std::vector<float>& chw, InputTransform* transform) {
  if (Status s = config.validate(); !s) {
    return {ErrorCode::kInvalidArgument, "image preprocessing: " + s.message()};
  }
  if (image.rgb == nullptr || image.width_px <= 0 || image.height_px <= 0) {
    return {ErrorCode::kInvalidArgument, "image preprocessing needs a non-empty RGB image (got " +
                                             std::to_string(image.width_px) + "x" +
                                             std::to_string(image.height_px) +
                                             (image.rgb == nullptr ? ", no pixels)" : ")")};
  }
  const int in_w = config.input_width_px;
  const int in_h = config.input_height_px;
  const int w = image.width_px;
  const int h = image.height_px;
  const std::size_t plane = static_cast<std::size_t>(in_w) * in_h;
  if (chw.size() != 3 * plane) chw.resize(3 * plane);

  const Layout l = computeLayout(w, h, config);
  // Per model channel k: which image channel it reads, and value = sample * a[k] + b[k].
  int src_channel[3];
  float a[3];
  float b[3];
  for (int k = 0; k < 3; ++k) {
    src_channel[k] = config.bgr ? 2 - k : k;
    a[k] = config.scale / config.std[k];
    b[k] = -config.mean[k] / config.std[k];
  }
  const float pad = static_cast<float>(config.pad_value);
  const std::size_t stride = static_cast<std::size_t>(w) * 3;
  float* out[3] = {chw.data(), chw.data() + plane, chw.data() + 2 * plane};
  const double ratio_x = static_cast<double>(w) / l.scaled_w;
  const double ratio_y = static_cast<double>(h) / l.scaled_h;
  // The column taps, once per call (a per-thread buffer: allocated on the first call only).
  thread_local std::vector<AxisSample> taps_x;
  taps_x.resize(static_cast<std::size_t>(in_w));
  for (int x = 0; x < in_w; ++x) taps_x[x] = sampleAxis(x, l.offset_x, l.scaled_w, w, ratio_x);
  for (int y = 0; y < in_h; ++y) {
    const AxisSample sy = sampleAxis(y, l.offset_y, l.scaled_h, h, ratio_y);
    const std::uint8_t* row0 = image.rgb + static_cast<std::size_t>(sy.i0) * stride;
    const std::uint8_t* row1 = image.rgb + static_cast<std::size_t>(sy.i1) * stride;
    const std::size_t row_base = static_cast<std::size_t>(y) * in_w;
    for (int x = 0; x < in_w; ++x) {
      const AxisSample& sx = taps_x[static_cast<std::size_t>(x)];
      const std::size_t o = row_base + static_cast<std::size_t>(x);
      if (!sy.inside || !sx.inside) {
        for (int k = 0; k < 3; ++k) out[k][o] = pad * a[k] + b[k];
        continue;
      }
      const std::size_t c0 = static_cast<std::size_t>(sx.i0) * 3;
      const std::size_t c1 = static_cast<std::size_t>(sx.i1) * 3;
      for (int k = 0; k < 3; ++k) {
        const int ch = src_channel[k];
        const float top =
            row0[c0 + ch] + sx.w1 * (static_cast<float>(row0[c1 + ch]) - row0[c0 + ch]);
        const float bottom =
            row1[c0 + ch] + sx.w1 * (static_cast<float>(row1[c1 + ch]) - row1[c0 + ch]);
        const float sample = top + sy.w1 * (bottom - top);
        out[k][o] = sample * a[k] + b[k];
      }
    }
  }
  if (transform != nullptr) *transform = computeInputTransform(w, h, config);
  return Status::ok();
}

}  // namespace divnav::models
