#pragma once
/// @file yolo_decode.hpp
/// Decoding of raw YOLO head outputs into boxes, and per-class non-maximum suppression, in plain
/// C++ (no runtime): the part of a YOLO detector that OpenCV 4.6 DNN cannot run inside the graph
/// (docs/perception.md, "Detectors"). Shared by the OpenCV DNN and the TorchScript detectors.
///
/// Heads:
/// - kYoloV8 (anchor-free, ultralytics YOLOv8/v11 `Detect` before DFL): channels
///   4 * reg_max + num_classes per anchor point; the anchor points of every level (stride s, grid
///   (H/s) x (W/s), row-major) one after the other in stride order, cell centre
///   c = (x + 0.5, y + 0.5). Channel side * reg_max + j is bin j of side l, t, r, b (in that
///   order); distance d = sum_j j * softmax_j (reg_max 1: the channel itself, no DFL, as
///   ultralytics' heads without DFL); box = ((cx - l) s, (cy - t) s, (cx + r) s,
///   (cy + b) s) in input pixels. Score of class k: sigmoid(channel 4 reg_max + k) (logits) or the
///   channel itself (probabilities). Either one tensor 1 x C x A (A = sum of the levels' cells)
///   or one tensor 1 x C x H_l x W_l per level.
/// - kYoloV7 (anchor-based, YOLOv7/v5 `IDetect` without `--grid`): per level one tensor
///   1 x (na * (5 + nc)) x H x W (channels first) or 1 x na x H x W x (5 + nc) (channels last),
///   fields x, y, w, h, obj, cls_0..; p = sigmoid(raw) (logits) or raw (probabilities);
///   centre = ((2 p_x - 0.5 + x) s, (2 p_y - 0.5 + y) s), size = ((2 p_w)^2 a_w, (2 p_h)^2 a_h)
///   with anchor a in input pixels; score of class k = p_obj * p_cls_k.
///
/// Per anchor (point or anchor box) only the best of the wanted classes is a candidate (ties: the
/// lower class index; with logits the best is taken on the logits, the sigmoid being monotonic),
/// and only if its score >= score_threshold; at most 30000 candidates (the best) enter NMS.
/// NMS runs per class on the input pixel boxes: candidates by descending score (ties: lower
/// anchor index first); a candidate is suppressed when its IoU with an already kept box of its
/// class is > nms_iou (strictly). The kept boxes are ordered by descending score (ties: lower
/// class, then lower anchor index), cut to max_detections, mapped back through the
/// InputTransform (image = (input - pad) / scale) and clipped to the image; a box with no area
/// left is dropped.
///
/// The class names and their matching are in yolo_classes.hpp, the frame flow both detectors
/// share in yolo_detector_base.hpp.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/models/image_preprocess.hpp"
#include "divnav/perception/detector.hpp"

namespace divnav::models {

enum class YoloHead {
  kYoloV8,  ///< Anchor-free, DFL box distances.
  kYoloV7,  ///< Anchor-based, obj * cls scores.
};

/// Memory layout of a YOLOv7-style level tensor.
enum class YoloV7Layout {
  kChannelsFirst,  ///< 1 x (na * (5 + nc)) x H x W (the Conv output, as exported).
  kChannelsLast,   ///< 1 x na x H x W x (5 + nc) (after IDetect's view + permute).
};

struct YoloDecodeConfig {
  YoloHead head = YoloHead::kYoloV8;
  int num_classes = 0;     ///< Classes the model scores (> 0).
  int input_width_px = 0;  ///< The model's input size; every stride divides it.
  int input_height_px = 0;
  std::vector<int> strides{8, 16, 32};  ///< One level per stride, in output order.
  int reg_max = 16;  ///< kYoloV8: DFL bins per side (1..64; 1: distances given directly).
  /// kYoloV8: one concatenated output (1 x C x A) instead of one per level (1 x C x H x W).
  bool concatenated = true;
  /// kYoloV7: per level, the anchors' (w, h) in input pixels; the same count on every level.
  std::vector<std::vector<std::array<float, 2>>> anchors;
  YoloV7Layout layout = YoloV7Layout::kChannelsFirst;
  /// The head gives logits (sigmoid applied here) or probabilities (kYoloV8: the class
  /// channels; kYoloV7: every channel).
  bool logits = true;
  float score_threshold = 0.25f;  ///< In [0, 1]; candidates need score >= it.
  float nms_iou = 0.45f;          ///< In [0, 1]; IoU > it with a kept box suppresses.
  int max_detections = 100;       ///< > 0.

  /// ok, or which field is wrong.
  Status validate() const;
};

/// One output tensor of the model: dense, row-major, float; dims[0..rank).
struct YoloTensorView {
  const float* data = nullptr;
  std::array<std::int64_t, 5> dims{};
  int rank = 0;

  std::int64_t elementCount() const noexcept;
};

/// A decoded box: class index, score, corners (x_min <= x_max, y_min <= y_max; input pixels
/// before NMS, image pixels in decode()'s result).
struct YoloBox {
  int class_index = 0;
  float score = 0.0f;
  float x_min = 0.0f;
  float y_min = 0.0f;
  float x_max = 0.0f;
  float y_max = 0.0f;
  std::int32_t anchor = 0;  ///< Anchor index in decode order (the deterministic tie-break).
};

/// Intersection over union of two boxes (0 when the union has no area).
float boxIou(const YoloBox& a, const YoloBox& b) noexcept;

/// The pixel box [floor(x_min), ceil(x_max)) x [floor(y_min), ceil(y_max)) of an image box.
PixelBox toPixelBox(const YoloBox& box) noexcept;

/// A tensor shape for error messages: "1x84x8400" ("(scalar)" for rank 0).
std::string shapeText(const std::int64_t* dims, int rank);

class YoloDecoder {
 public:
  /// kInvalidArgument for an invalid config.
  static Expected<YoloDecoder> create(const YoloDecodeConfig& config);

  const YoloDecodeConfig& config() const noexcept { return config_; }
  /// How many output tensors decode() takes.
  int outputCount() const noexcept { return static_cast<int>(expected_.size()); }
  /// The shape output `i` must have ("1x144x8400").
  std::string expectedShape(int i) const;
  /// Whether `view`'s shape is the one output `i` must have.
  bool shapeMatches(int i, const YoloTensorView& view) const noexcept;

  /// Decodes `outputs` (outputCount() tensors, in stride order), NMS, maps to the image
  /// (image_width_px x image_height_px) and writes the kept boxes into `out` (cleared first).
  /// `class_mask`: empty = every class, else num_classes flags (non-zero = wanted).
  /// kSizeMismatch for a wrong number or shape of outputs or mask, kNonFinite for NaN or
  /// infinity anywhere in the outputs, kInvalidArgument for an empty image or a transform with
  /// a non-positive scale; `out` is then empty. Allocation-free once the scratch has grown.
  Status decode(std::span<const YoloTensorView> outputs, std::span<const std::uint8_t> class_mask,
                const InputTransform& transform, int image_width_px, int image_height_px,
                std::vector<YoloBox>& out);

 private:
  explicit YoloDecoder(const YoloDecodeConfig& config);
  void candidatesV8(std::span<const YoloTensorView> outputs, std::span<const std::uint8_t> mask);
  void candidatesV7(std::span<const YoloTensorView> outputs, std::span<const std::uint8_t> mask);
  void nms(std::vector<YoloBox>& out);

  YoloDecodeConfig config_;
  std::vector<std::array<std::int64_t, 5>> expected_;  ///< Shape of each output.
  std::vector<int> expected_rank_;
  std::vector<YoloBox> candidates_;
  std::vector<float> bins_;        ///< DFL softmax scratch (reg_max).
  std::vector<float> best_value_;  ///< kYoloV8: per cell of a level, its best class value.
  std::vector<int> best_class_;
};

}  // namespace divnav::models
