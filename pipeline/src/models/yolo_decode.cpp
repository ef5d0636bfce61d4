#include "divnav/models/yolo_decode.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <fstream>

namespace divnav::models {

namespace {

Status invalid(const std::string& what) { return {ErrorCode::kInvalidArgument, what}; }

bool probability(float p) { return std::isfinite(p) && p >= 0.0f && p <= 1.0f; }

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

/// Candidate order inside one class: descending score, then ascending anchor.
bool higher(const YoloBox& a, const YoloBox& b) {
  if (a.score != b.score) return a.score > b.score;
  return a.anchor < b.anchor;
}

constexpr std::size_t kMaxCandidates = 30000;  ///< Before NMS (ultralytics' max_nms).

}  // namespace

std::string shapeText(const std::int64_t* dims, int rank) {
  std::string s;
  for (int i = 0; i < rank; ++i) {
    if (i > 0) s += 'x';
    s += std::to_string(dims[i]);
  }
  return s.empty() ? "(scalar)" : s;
}

Status YoloDecodeConfig::validate() const {
  if (num_classes <= 0 || num_classes > 100000) return invalid("num_classes must be 1..100000");
  if (input_width_px <= 0 || input_height_px <= 0 || input_width_px > 8192 ||
      input_height_px > 8192) {
    return invalid("the input size must be 1..8192 pixels per side");
  }
  if (strides.empty() || strides.size() > 8) return invalid("strides must list 1..8 strides");
  for (const int s : strides) {
    if (s <= 0 || input_width_px % s != 0 || input_height_px % s != 0) {
      return invalid("stride " + std::to_string(s) + " must be > 0 and divide the input size " +
                     std::to_string(input_width_px) + "x" + std::to_string(input_height_px));
    }
  }
  if (head == YoloHead::kYoloV8) {
    if (reg_max < 1 || reg_max > 64) return invalid("reg_max must be 1..64");
    if (!anchors.empty()) return invalid("anchors are for the yolov7 head only");
  } else {
    if (anchors.size() != strides.size()) {
      return invalid("anchors must give one list per stride (" + std::to_string(strides.size()) +
                     "), got " + std::to_string(anchors.size()));
    }
    for (const auto& level : anchors) {
      if (level.empty() || level.size() != anchors[0].size()) {
        return invalid("every level needs the same number (>= 1) of anchors");
      }
      for (const auto& a : level) {
        if (!(std::isfinite(a[0]) && std::isfinite(a[1]) && a[0] > 0.0f && a[1] > 0.0f)) {
          return invalid("anchor sizes must be finite and > 0");
        }
      }
    }
  }
  if (!probability(score_threshold)) return invalid("score_threshold must be in [0, 1]");
  if (!probability(nms_iou)) return invalid("nms_iou must be in [0, 1]");
  if (max_detections <= 0 || max_detections > 100000) {
    return invalid("max_detections must be 1..100000");
  }
  return Status::ok();
}

std::int64_t YoloTensorView::elementCount() const noexcept {
  std::int64_t n = 1;
  for (int i = 0; i < rank; ++i) n *= dims[static_cast<std::size_t>(i)];
  return n;
}

float boxIou(const YoloBox& a, const YoloBox& b) noexcept {
  const float iw = std::min(a.x_max, b.x_max) - std::max(a.x_min, b.x_min);
  const float ih = std::min(a.y_max, b.y_max) - std::max(a.y_min, b.y_min);
  const float inter = (iw > 0.0f && ih > 0.0f) ? iw * ih : 0.0f;
  const float uni =
      (a.x_max - a.x_min) * (a.y_max - a.y_min) + (b.x_max - b.x_min) * (b.y_max - b.y_min) - inter;
  return uni > 0.0f ? inter / uni : 0.0f;
}

PixelBox toPixelBox(const YoloBox& box) noexcept {
  return {static_cast<int>(std::floor(box.x_min)), static_cast<int>(std::floor(box.y_min)),
          static_cast<int>(std::ceil(box.x_max)), static_cast<int>(std::ceil(box.y_max))};
}

Expected<YoloDecoder> YoloDecoder::create(const YoloDecodeConfig& config) {
  if (Status s = config.validate(); !s) return s;
  return YoloDecoder(config);
}

YoloDecoder::YoloDecoder(const YoloDecodeConfig& config) : config_(config) {
  const std::int64_t nc = config.num_classes;
  if (config.head == YoloHead::kYoloV8) {
    const std::int64_t channels = 4 * static_cast<std::int64_t>(config.reg_max) + nc;
    if (config.concatenated) {
      std::int64_t anchors = 0;
      for (const int s : config.strides) {
        anchors +=
            static_cast<std::int64_t>(config.input_height_px / s) * (config.input_width_px / s);
      }
      expected_.push_back({1, channels, anchors, 0, 0});
      expected_rank_.push_back(3);
    } else {
      for (const int s : config.strides) {
        expected_.push_back(
            {1, channels, config.input_height_px / s, config.input_width_px / s, 0});
        expected_rank_.push_back(4);
      }
    }
    bins_.resize(static_cast<std::size_t>(config.reg_max));
  } else {
    const std::int64_t na = static_cast<std::int64_t>(config.anchors[0].size());
    for (const int s : config.strides) {
      const std::int64_t h = config.input_height_px / s, w = config.input_width_px / s;
      if (config.layout == YoloV7Layout::kChannelsFirst) {
        expected_.push_back({1, na * (5 + nc), h, w, 0});
        expected_rank_.push_back(4);
      } else {
        expected_.push_back({1, na, h, w, 5 + nc});
        expected_rank_.push_back(5);
      }
    }
  }
}

std::string YoloDecoder::expectedShape(int i) const {
  const auto k = static_cast<std::size_t>(i);
  return shapeText(expected_[k].data(), expected_rank_[k]);
}

bool YoloDecoder::shapeMatches(int i, const YoloTensorView& view) const noexcept {
  const auto k = static_cast<std::size_t>(i);
  if (view.rank != expected_rank_[k]) return false;
  for (int d = 0; d < view.rank; ++d) {
    if (view.dims[static_cast<std::size_t>(d)] != expected_[k][static_cast<std::size_t>(d)])
      return false;
  }
  return true;
}

Status YoloDecoder::decode(std::span<const YoloTensorView> outputs,
                           std::span<const std::uint8_t> class_mask,
                           const InputTransform& transform, int image_width_px, int image_height_px,
                           std::vector<YoloBox>& out) {
  out.clear();
  if (outputs.size() != expected_.size()) {
    return {ErrorCode::kSizeMismatch, "the model gave " + std::to_string(outputs.size()) +
                                          " output tensors, the head needs " +
                                          std::to_string(expected_.size())};
  }
  if (!class_mask.empty() && class_mask.size() != static_cast<std::size_t>(config_.num_classes)) {
    return {ErrorCode::kSizeMismatch, "the class mask has " + std::to_string(class_mask.size()) +
                                          " entries for " + std::to_string(config_.num_classes) +
                                          " classes"};
  }
  if (image_width_px <= 0 || image_height_px <= 0) return invalid("the image is empty");
  if (!(transform.scale_x > 0.0f && transform.scale_y > 0.0f && std::isfinite(transform.scale_x) &&
        std::isfinite(transform.scale_y) && std::isfinite(transform.pad_x_px) &&
        std::isfinite(transform.pad_y_px))) {
    return invalid("the input transform needs finite scales > 0 and finite pads");
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const YoloTensorView& v = outputs[i];
    if (v.data == nullptr || !shapeMatches(static_cast<int>(i), v)) {
      return {ErrorCode::kSizeMismatch,
              "output " + std::to_string(i) + " is " +
                  (v.data == nullptr ? std::string("missing") : shapeText(v.dims.data(), v.rank)) +
                  ", the card's head needs " + expectedShape(static_cast<int>(i))};
    }
    const std::int64_t n = v.elementCount();
    // A branch-free scan first (it vectorises): NaN and infinity have every exponent bit set.
    // The element is looked up only on failure.
    std::uint32_t non_finite = 0;
    for (std::int64_t j = 0; j < n; ++j) {
      non_finite |= static_cast<std::uint32_t>(
          (std::bit_cast<std::uint32_t>(v.data[j]) & 0x7f800000u) == 0x7f800000u);
    }
    if (non_finite == 0) continue;
    for (std::int64_t j = 0; j < n; ++j) {
      if (!std::isfinite(v.data[j])) {
        return {ErrorCode::kNonFinite, "output " + std::to_string(i) + " holds " +
                                           (std::isnan(v.data[j]) ? "NaN" : "infinity") +
                                           " (at element " + std::to_string(j) + ")"};
      }
    }
  }

  candidates_.clear();
  if (config_.head == YoloHead::kYoloV8) {
    candidatesV8(outputs, class_mask);
  } else {
    candidatesV7(outputs, class_mask);
  }
  nms(out);

  const float w = static_cast<float>(image_width_px), h = static_cast<float>(image_height_px);
  std::size_t kept = 0;
  for (const YoloBox& b : out) {
    YoloBox m = b;
    m.x_min = std::clamp((b.x_min - transform.pad_x_px) / transform.scale_x, 0.0f, w);
    m.x_max = std::clamp((b.x_max - transform.pad_x_px) / transform.scale_x, 0.0f, w);
    m.y_min = std::clamp((b.y_min - transform.pad_y_px) / transform.scale_y, 0.0f, h);
    m.y_max = std::clamp((b.y_max - transform.pad_y_px) / transform.scale_y, 0.0f, h);
    if (m.x_max > m.x_min && m.y_max > m.y_min) out[kept++] = m;
  }
  out.resize(kept);
  return Status::ok();
}

void YoloDecoder::candidatesV8(std::span<const YoloTensorView> outputs,
                               std::span<const std::uint8_t> mask) {
  const int reg_max = config_.reg_max;
  const int nc = config_.num_classes;
  const std::int64_t total = config_.concatenated ? expected_[0][2] : 0;
  std::int64_t offset = 0;  // anchor index of the level's first cell
  for (std::size_t level = 0; level < config_.strides.size(); ++level) {
    const int stride = config_.strides[level];
    const int gh = config_.input_height_px / stride, gw = config_.input_width_px / stride;
    // Channel c of cell i: base[c * channel_stride + i].
    const float* base = config_.concatenated ? outputs[0].data + offset : outputs[level].data;
    const std::int64_t channel_stride =
        config_.concatenated ? total : static_cast<std::int64_t>(gh) * gw;
    // The best wanted class of every cell, channel by channel (contiguous reads). The sigmoid is
    // monotonic: the best logit is the best score (ties: the lower class, as the scores).
    const std::size_t cells = static_cast<std::size_t>(gh) * static_cast<std::size_t>(gw);
    best_value_.assign(cells, 0.0f);
    best_class_.assign(cells, -1);
    for (int k = 0; k < nc; ++k) {
      if (!mask.empty() && mask[static_cast<std::size_t>(k)] == 0) continue;
      const float* row = base + (4 * static_cast<std::int64_t>(reg_max) + k) * channel_stride;
      for (std::size_t i = 0; i < cells; ++i) {
        if (best_class_[i] < 0 || row[i] > best_value_[i]) {
          best_value_[i] = row[i];
          best_class_[i] = k;
        }
      }
    }
    for (int y = 0; y < gh; ++y) {
      for (int x = 0; x < gw; ++x) {
        const std::int64_t i = static_cast<std::int64_t>(y) * gw + x;
        const int best = best_class_[static_cast<std::size_t>(i)];
        const float raw = best_value_[static_cast<std::size_t>(i)];
        const float best_score = config_.logits ? sigmoid(raw) : raw;
        if (best < 0 || !(best_score >= config_.score_threshold)) continue;
        float dist[4];
        for (int side = 0; side < 4; ++side) {
          if (reg_max == 1) {  // no DFL (ultralytics' DFL is the identity for one bin)
            dist[side] = base[static_cast<std::int64_t>(side) * channel_stride + i];
            continue;
          }
          float max_logit = -INFINITY;
          for (int j = 0; j < reg_max; ++j) {
            const float v =
                base[(static_cast<std::int64_t>(side) * reg_max + j) * channel_stride + i];
            bins_[static_cast<std::size_t>(j)] = v;
            max_logit = std::max(max_logit, v);
          }
          float sum = 0.0f, expectation = 0.0f;
          for (int j = 0; j < reg_max; ++j) {
            const float e = std::exp(bins_[static_cast<std::size_t>(j)] - max_logit);
            sum += e;
            expectation += static_cast<float>(j) * e;
          }
          dist[side] = expectation / sum;
        }
        const float cx = static_cast<float>(x) + 0.5f, cy = static_cast<float>(y) + 0.5f;
        const float s = static_cast<float>(stride);
        YoloBox b;
        b.class_index = best;
        b.score = best_score;
        b.x_min = (cx - dist[0]) * s;
        b.y_min = (cy - dist[1]) * s;
        b.x_max = (cx + dist[2]) * s;
        b.y_max = (cy + dist[3]) * s;
        b.anchor = static_cast<std::int32_t>(offset + i);
        candidates_.push_back(b);
      }
    }
    offset += static_cast<std::int64_t>(gh) * gw;
  }
}

void YoloDecoder::candidatesV7(std::span<const YoloTensorView> outputs,
                               std::span<const std::uint8_t> mask) {
  const int nc = config_.num_classes;
  const std::int64_t fields = 5 + static_cast<std::int64_t>(nc);
  std::int64_t anchor_index = 0;
  for (std::size_t level = 0; level < config_.strides.size(); ++level) {
    const int stride = config_.strides[level];
    const int gh = config_.input_height_px / stride, gw = config_.input_width_px / stride;
    const std::int64_t cells = static_cast<std::int64_t>(gh) * gw;
    const auto& level_anchors = config_.anchors[level];
    const float* data = outputs[level].data;
    for (std::size_t a = 0; a < level_anchors.size(); ++a) {
      for (int y = 0; y < gh; ++y) {
        for (int x = 0; x < gw; ++x, ++anchor_index) {
          const std::int64_t cell = static_cast<std::int64_t>(y) * gw + x;
          // Field f of this anchor and cell: data[first + f * field_stride].
          std::int64_t first = 0, field_stride = 0;
          if (config_.layout == YoloV7Layout::kChannelsFirst) {
            first = static_cast<std::int64_t>(a) * fields * cells + cell;
            field_stride = cells;
          } else {
            first = (static_cast<std::int64_t>(a) * cells + cell) * fields;
            field_stride = 1;
          }
          const auto p = [&](std::int64_t f) {
            const float raw = data[first + f * field_stride];
            return config_.logits ? sigmoid(raw) : raw;
          };
          const float obj = p(4);
          // With logits every class probability is <= 1: obj bounds the score.
          if (config_.logits && !(obj >= config_.score_threshold)) continue;
          // The best class by its raw value (the sigmoid is monotonic; ties: the lower class).
          int best = -1;
          float best_raw = 0.0f;
          for (int k = 0; k < nc; ++k) {
            if (!mask.empty() && mask[static_cast<std::size_t>(k)] == 0) continue;
            const float raw = data[first + (5 + k) * field_stride];
            if (best < 0 || raw > best_raw) {
              best = k;
              best_raw = raw;
            }
          }
          if (best < 0) continue;
          const float best_score = obj * (config_.logits ? sigmoid(best_raw) : best_raw);
          if (!(best_score >= config_.score_threshold)) continue;
          const float s = static_cast<float>(stride);
          const float cx = (2.0f * p(0) - 0.5f + static_cast<float>(x)) * s;
          const float cy = (2.0f * p(1) - 0.5f + static_cast<float>(y)) * s;
          const float tw = 2.0f * p(2), th = 2.0f * p(3);
          const float bw = tw * tw * level_anchors[a][0], bh = th * th * level_anchors[a][1];
          YoloBox b;
          b.class_index = best;
          b.score = best_score;
          b.x_min = cx - 0.5f * bw;
          b.y_min = cy - 0.5f * bh;
          b.x_max = cx + 0.5f * bw;
          b.y_max = cy + 0.5f * bh;
          b.anchor = static_cast<std::int32_t>(anchor_index);
          candidates_.push_back(b);
        }
      }
    }
  }
}

void YoloDecoder::nms(std::vector<YoloBox>& out) {
  std::vector<YoloBox>& c = candidates_;
  if (c.size() > kMaxCandidates) {
    std::nth_element(c.begin(), c.begin() + kMaxCandidates, c.end(), higher);
    c.resize(kMaxCandidates);
  }
  std::sort(c.begin(), c.end(), [](const YoloBox& a, const YoloBox& b) {
    if (a.class_index != b.class_index) return a.class_index < b.class_index;
    return higher(a, b);
  });
  for (std::size_t begin = 0; begin < c.size();) {
    std::size_t end = begin;
    while (end < c.size() && c[end].class_index == c[begin].class_index) ++end;
    const std::size_t first_kept = out.size();
    for (std::size_t i = begin; i < end; ++i) {
      bool suppressed = false;
      for (std::size_t k = first_kept; k < out.size() && !suppressed; ++k) {
        suppressed = boxIou(c[i], out[k]) > config_.nms_iou;
      }
      if (!suppressed) out.push_back(c[i]);
    }
    begin = end;
  }
  std::sort(out.begin(), out.end(), [](const YoloBox& a, const YoloBox& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.class_index != b.class_index) return a.class_index < b.class_index;
    return a.anchor < b.anchor;
  });
  if (out.size() > static_cast<std::size_t>(config_.max_detections)) {
    out.resize(static_cast<std::size_t>(config_.max_detections));
  }
}

}  // namespace divnav::models
