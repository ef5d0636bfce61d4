#pragma once
/// @file image_preprocess.hpp
/// A camera frame (8-bit RGB, any size) into a model's input tensor, as its model card says:
/// resize (stretch to the input size, letterbox: keep the aspect ratio and pad, or centre crop),
/// channel order, scale, per-channel mean and std. Shared by the image encoders and the detectors.
///
/// Resampling is bilinear with half-pixel centres (PyTorch's align_corners=false, OpenCV's
/// INTER_LINEAR), edge pixels replicated, computed in float, without antialiasing: a large
/// downscale aliases (CLIP's own Python preprocessing uses PIL bicubic with antialiasing, so its
/// inputs differ slightly; docs/perception.md).

#include <array>
#include <string_view>
#include <vector>

#include "divnav/core/rgb_image.hpp"
#include "divnav/core/status.hpp"

namespace divnav::models {

enum class ResizeMode {
  kStretch,    ///< Both axes scaled to the input size (the aspect ratio may change).
  kLetterbox,  ///< One scale for both axes so the image fits; the rest padded (YOLO).
  /// One scale for both axes so the image covers the input; the overhang cut off equally on both
  /// sides (CLIP's Resize + CenterCrop). The cut-off borders are not seen by the model, so image
  /// encoders refuse it (their patch grid must cover the whole image, core/patch_grid.hpp).
  kCenterCrop,
};

/// "stretch", "letterbox", "center_crop".
const char* toString(ResizeMode mode) noexcept;
/// The mode a card names ("stretch" | "letterbox" | "center_crop"); kParse for another word.
Expected<ResizeMode> parseResizeMode(std::string_view name);

struct ImagePreprocessing {
  int input_width_px = 0;  ///< The model's input size (required, > 0).
  int input_height_px = 0;
  ResizeMode resize = ResizeMode::kStretch;
  bool bgr = false;             ///< Channel order the model expects (false: R, G, B).
  float scale = 1.0f / 255.0f;  ///< Multiplies the 0-255 value before mean and std.
  std::array<float, 3> mean{0.0f, 0.0f, 0.0f};  ///< Per channel, in the model's channel order.
  std::array<float, 3> std{1.0f, 1.0f, 1.0f};   ///< Per channel (> 0), in the model's order.
  int pad_value = 114;  ///< Letterbox padding, 0-255, before scale / mean / std.

  /// Largest input side accepted (a guard against a typo in a card allocating gigabytes).
  static constexpr int kMaxInputSidePx = 8192;

  /// ok, or which field is wrong (kInvalidArgument).
  Status validate() const;
};

/// Where the image sits in the model input: input = image * scale + pad (per axis, pixels).
/// Coordinates are continuous pixel-edge coordinates: the image spans [0, W] x [0, H], the input
/// [0, input_width_px] x [0, input_height_px], pixel u covers [u, u + 1] (a pixel-centre
/// coordinate of docs/conventions.md is this minus 0.5). A box the model found maps back to the
/// image by image = (input - pad) / scale. pad is negative for kCenterCrop.
struct InputTransform {
  float scale_x = 1.0f;
  float scale_y = 1.0f;
  float pad_x_px = 0.0f;
  float pad_y_px = 0.0f;
};

/// The transform preprocessImage applies to an image of width x height (both > 0) for `config`
/// (assumed valid). Letterbox: scale = min(in_w / w, in_h / h), the scaled image is
/// round(w * scale) x round(h * scale) (at least 1), padded by floor((in - scaled) / 2) on the
/// left / top. Center crop: scale = max(...), the same rounding, the crop offset is
/// floor((scaled - in) / 2). The per-axis scale reported is scaled size / image size.
InputTransform computeInputTransform(int width_px, int height_px,
                                     const ImagePreprocessing& config) noexcept;

/// Fills `chw` (resized to 3 * input_height_px * input_width_px; planar, channel-major: the
/// layout of a 1 x 3 x H x W tensor) from `image`. Value of input channel k (k-th channel in the
/// model's order: R, G, B or B, G, R) = (sample * scale - mean[k]) / std[k], where sample is the
/// bilinear sample of the image (or pad_value in the letterbox padding). kInvalidArgument for an
/// empty image or an invalid config (then `chw` is unchanged). Allocates only when `chw` is
/// smaller than needed (and a per-thread table of column taps on the first call or when the input
/// width grows).
Status preprocessImage(const RgbImageView& image, const ImagePreprocessing& config,
                       std::vector<float>& chw, InputTransform* transform = nullptr);

}  // namespace divnav::models
