// Validation and views of the dataflow messages.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "divnav/core/rigid_pose.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"

namespace divnav::dataflow {

namespace {
bool allFinite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}
}  // namespace

DepthImageView ObservationMsg::depthView() const noexcept {
  return DepthImageView{depth_m.data(), width_px, height_px};
}

RgbImageView ObservationMsg::rgbView() const noexcept {
  return RgbImageView{rgb.empty() ? nullptr : rgb.data(), width_px, height_px};
}

LabelImageView ObservationMsg::labelView() const noexcept {
  return LabelImageView{labels.empty() ? nullptr : labels.data(), width_px, height_px};
}

Status PoseMsg::validate() const { return validateRigidTransform(T_W_C); }

Status ObservationMsg::validate() const {
  if (width_px <= 0 || height_px <= 0) {
    return {ErrorCode::kInvalidArgument, "observation: non-positive image size"};
  }
  const std::size_t n = static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px);
  if (depth_m.size() != n) {
    return {ErrorCode::kSizeMismatch, "observation: depth has " + std::to_string(depth_m.size()) +
                                          " values for " + std::to_string(width_px) + "x" +
                                          std::to_string(height_px) + " pixels"};
  }
  if (!rgb.empty() && rgb.size() != 3 * n) {
    return {ErrorCode::kSizeMismatch, "observation: rgb has " + std::to_string(rgb.size()) +
                                          " bytes, expected " + std::to_string(3 * n)};
  }
  if (!labels.empty() && labels.size() != n) {
    return {ErrorCode::kSizeMismatch, "observation: label image has " +
                                          std::to_string(labels.size()) + " pixels, expected " +
                                          std::to_string(n)};
  }
  if (Status s = intrinsics.validate(); !s) return s;
  if (intrinsics.width_px != width_px || intrinsics.height_px != height_px) {
    return {ErrorCode::kSizeMismatch, "observation: intrinsics are for another image size"};
  }
  return validateRigidTransform(T_W_C);
}

PatchGridView PatchEmbeddingsMsg::view() const noexcept {
  return PatchGridView{data.data(), rows, cols, dim};
}

Status PatchEmbeddingsMsg::validate() const {
  if (rows <= 0 || cols <= 0 || dim <= 0) {
    return {ErrorCode::kInvalidArgument, "patch embeddings: non-positive grid or dim"};
  }
  const std::size_t n = static_cast<std::size_t>(rows) * cols * dim;
  if (data.size() != n) {
    return {ErrorCode::kSizeMismatch, "patch embeddings: " + std::to_string(data.size()) +
                                          " values for " + std::to_string(rows) + "x" +
                                          std::to_string(cols) + "x" + std::to_string(dim)};
  }
  if (!allFinite(data)) return {ErrorCode::kNonFinite, "patch embeddings: non-finite value"};
  return Status::ok();
}

namespace {

Status checkUnitRows(const std::vector<float>& values, std::size_t rows, int dim,
                     const char* what) {
  for (std::size_t q = 0; q < rows; ++q) {
    double norm2 = 0.0;
    for (int k = 0; k < dim; ++k) {
      const float v = values[q * dim + k];
      if (!std::isfinite(v)) {
        return {ErrorCode::kNonFinite, std::string("query set: non-finite ") + what};
      }
      norm2 += static_cast<double>(v) * v;
    }
    if (std::abs(std::sqrt(norm2) - 1.0) > 1e-3) {
      return {ErrorCode::kInvalidArgument, std::string("query set: ") + what + " " +
                                               std::to_string(q) + " is not unit norm (" +
                                               std::to_string(std::sqrt(norm2)) + ")"};
    }
  }
  return Status::ok();
}

}  // namespace

Status QuerySetMsg::validate() const {
  if (!decomposition.understood) {
    if (!texts.empty() || !embeddings.empty() || !relation_texts.empty() ||
        !relation_embeddings.empty()) {
      return {ErrorCode::kInvalidArgument,
              "query set: a decomposition that is not understood has no texts"};
    }
    if (decomposition.not_understood_reason.empty()) {
      return {ErrorCode::kInvalidArgument, "query set: not understood, but no reason given"};
    }
    return Status::ok();
  }
  if (texts.empty() || texts.size() > 16) {
    return {ErrorCode::kInvalidArgument,
            "query set: " + std::to_string(texts.size()) + " texts (1..16 allowed)"};
  }
  if (relation_texts.size() > 16) {
    return {ErrorCode::kInvalidArgument, "query set: " + std::to_string(relation_texts.size()) +
                                             " relation texts (0..16 allowed)"};
  }
  if (embedding_dim <= 0 || embeddings.size() != texts.size() * embedding_dim) {
    return {ErrorCode::kSizeMismatch, "query set: embeddings do not match texts x dim"};
  }
  if (relation_embeddings.size() != relation_texts.size() * embedding_dim) {
    return {ErrorCode::kSizeMismatch,
            "query set: relation embeddings do not match relation texts x dim"};
  }
  if (Status s = checkUnitRows(embeddings, texts.size(), embedding_dim, "embedding"); !s) {
    return s;
  }
  return checkUnitRows(relation_embeddings, relation_texts.size(), embedding_dim,
                       "relation embedding");
}

Status MapWindowMsg::validate() const {
  if (grid_size_x <= 0 || grid_size_y <= 0 || layers <= 0 || layers > 64) {
    return {ErrorCode::kInvalidArgument, "map window: bad grid size or layer count"};
  }
  const CellWindow& w = window;
  if (w.x_begin < 0 || w.y_begin < 0 || w.size_x < 0 || w.size_y < 0 ||
      w.x_begin + w.size_x > grid_size_x || w.y_begin + w.size_y > grid_size_y) {
    return {ErrorCode::kOutOfRange, "map window: window outside the grid"};
  }
  if (values.size() != static_cast<std::size_t>(w.cells()) * layers) {
    return {ErrorCode::kSizeMismatch, "map window: values do not match window x layers"};
  }
  if (!allFinite(values)) return {ErrorCode::kNonFinite, "map window: non-finite value"};
  if (evidence.valid) {
    const SatisfactionEvidence& e = evidence;
    const int cells = grid_size_x * grid_size_y;
    if (!std::isfinite(e.level) || !std::isfinite(e.peak)) {
      return {ErrorCode::kNonFinite, "map window: non-finite evidence"};
    }
    if (e.texts.size() > SatisfactionEvidence::kMaxPeaks || e.peak_cell < -1 ||
        e.peak_cell >= cells) {
      return {ErrorCode::kOutOfRange, "map window: evidence peak outside the grid"};
    }
    for (const TextPeak& t : e.texts) {
      if (t.layer < 0 || t.layer >= 64 || t.cell < -1 || t.cell >= cells ||
          !std::isfinite(t.value)) {
        return {ErrorCode::kOutOfRange, "map window: bad evidence text peak"};
      }
    }
  }
  return Status::ok();
}

void applyWindow(const MapWindowMsg& msg, std::vector<float>& dense) {
  const std::size_t cells = static_cast<std::size_t>(msg.grid_size_x) * msg.grid_size_y;
  if (dense.size() != cells * msg.layers) dense.assign(cells * msg.layers, 0.0f);
  const CellWindow& w = msg.window;
  for (int l = 0; l < msg.layers; ++l) {
    for (int wy = 0; wy < w.size_y; ++wy) {
      const float* src =
          msg.values.data() + (static_cast<std::size_t>(l) * w.size_y + wy) * w.size_x;
      float* dst = dense.data() + l * cells +
                   static_cast<std::size_t>(w.y_begin + wy) * msg.grid_size_x + w.x_begin;
      std::memcpy(dst, src, sizeof(float) * w.size_x);
    }
  }
}

float* copyWindowOut(const float* dense, int grid_size_x, const CellWindow& w, float* dst) {
  for (int iy = w.y_begin; iy < w.y_begin + w.size_y; ++iy) {
    const float* row = dense + static_cast<std::size_t>(iy) * grid_size_x + w.x_begin;
    dst = std::copy(row, row + w.size_x, dst);
  }
  return dst;
}

}  // namespace divnav::dataflow
