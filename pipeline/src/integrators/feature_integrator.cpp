#include "divnav/integrators/feature_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "divnav/core/rigid_pose.hpp"

namespace divnav {

FeatureIntegrator::FeatureIntegrator(const GridGeometry& grid, int feature_dim,
                                     const IntegrationConfig& config)
    : grid_(grid), feature_dim_(feature_dim), config_(config) {
  blur_half_width_ = std::max(0, blurHalfWidthCells(config_.blur_radius_m, grid_.cell_size_m));
  slot_of_cell_.assign(static_cast<std::size_t>(grid_.cellCount()), -1);
  dst_of_cell_.assign(static_cast<std::size_t>(grid_.cellCount()), -1);
  const int r = blur_half_width_;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) kernel_d2_.push_back(static_cast<double>(dx * dx + dy * dy));
  }
}

Status FeatureIntegrator::validate(const FrameInput& frame) const {
  if (Status s = frame.intrinsics.validate(); !s) return s;
  if (frame.depth.depth_m == nullptr || frame.depth.width_px <= 0 || frame.depth.height_px <= 0) {
    return {ErrorCode::kInvalidArgument, "depth image is empty"};
  }
  if (frame.depth.width_px != frame.intrinsics.width_px ||
      frame.depth.height_px != frame.intrinsics.height_px) {
    return {ErrorCode::kSizeMismatch,
            "depth is " + std::to_string(frame.depth.width_px) + "x" +
                std::to_string(frame.depth.height_px) + " but the intrinsics are for " +
                std::to_string(frame.intrinsics.width_px) + "x" +
                std::to_string(frame.intrinsics.height_px) +
                " (scale the intrinsics with the image; frames are never resampled silently)"};
  }
  if (Status s = validateRigidTransform(frame.T_W_C); !s) return s;
  if (frame.patches.dim != feature_dim_) {
    return {ErrorCode::kSizeMismatch, "patch embeddings have dim " +
                                          std::to_string(frame.patches.dim) + ", the map expects " +
                                          std::to_string(feature_dim_)};
  }
  if (Status s = frame.patches.validate(); !s) return s;
  return Status::ok();
}

Status FeatureIntegrator::integrate(const FrameInput& frame, CellMeasurements& out) {
  out.clear();
  out.feature_dim = feature_dim_;
  stats_ = {};
  if (Status s = validate(frame); !s) return s;

  const DepthImageView& depth = frame.depth;
  const CameraIntrinsics& k = frame.intrinsics;
  const int w = depth.width_px;
  const int h = depth.height_px;
  const PatchGridView& patches = frame.patches;
  const int patch_count = static_cast<int>(patches.patchCount());
  stats_.pixels = static_cast<std::int64_t>(w) * h;

  computePixelWeights(depth, k, config_, weight_scratch_, weights_);

  // Bilinear taps of each pixel column / row into the patch grid.
  taps_x_.resize(w);
  taps_y_.resize(h);
  for (int u = 0; u < w; ++u) taps_x_[u] = bilinearTap(u, w, patches.grid_cols);
  for (int v = 0; v < h; ++v) taps_y_[v] = bilinearTap(v, h, patches.grid_rows);
  inverse_patch_norm_.resize(patch_count);
  for (int p = 0; p < patch_count; ++p) {
    const float* e = patches.patch(p);
    double n2 = 0.0;
    for (int j = 0; j < feature_dim_; ++j) n2 += static_cast<double>(e[j]) * e[j];
    inverse_patch_norm_[p] = static_cast<float>(1.0 / std::sqrt(n2));
  }

  const Eigen::Matrix3d R_W_C = frame.T_W_C.topLeftCorner<3, 3>();
  const Eigen::Vector3d t_W_C = frame.T_W_C.block<3, 1>(0, 3);
  ray_columns_.resize(w);
  for (int u = 0; u < w; ++u) ray_columns_[u] = rayColumnPart(u, k, R_W_C);
  slot_cell_.clear();
  slot_weight_sum_.clear();
  slot_pixel_count_.clear();
  slot_obstacle_.clear();
  triplets_.clear();
  const auto min_weight = static_cast<float>(config_.min_pixel_weight);
  for (int v = 0; v < h; ++v) {
    const BilinearTap ty = taps_y_[v];
    const Eigen::Vector3d ray_row = rayRowPart(v, k, R_W_C);
    std::int32_t run_slot = -1;
    int run_tap = -1;
    std::size_t run_begin = 0;
    for (int u = 0; u < w; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * w + u;
      const float d = depth.depth_m[pixel];
      if (!isValidDepth(d, config_.max_depth_m)) continue;
      ++stats_.valid_depth_pixels;
      const float s = weights_[pixel];
      if (!(s > min_weight)) continue;
      ++stats_.weighted_pixels;
      const ProjectedPixel pp = projectPixel(ray_columns_[u], ray_row, d, t_W_C, config_);
      const auto cell = grid_.cellAt(pp.p_W.x(), pp.p_W.y());
      if (!cell) {
        ++stats_.out_of_map_pixels;
        continue;
      }
      stats_.obstacle_pixels += pp.obstacle;
      stats_.hole_pixels += pp.hole;
      const std::int32_t linear = grid_.linear(*cell);
      std::int32_t slot = slot_of_cell_[linear];
      if (slot < 0) {
        slot = static_cast<std::int32_t>(slot_cell_.size());
        slot_of_cell_[linear] = slot;
        slot_cell_.push_back(linear);
        slot_weight_sum_.push_back(0.0);
        slot_pixel_count_.push_back(0);
        slot_obstacle_.push_back(0);
      }
      slot_weight_sum_[slot] += s;
      slot_pixel_count_[slot] += 1;
      slot_obstacle_[slot] |= static_cast<std::uint8_t>(pp.obstacle);
      // Four bilinear taps per pixel, always pushed in the same order so that consecutive pixels
      // of a row with the same cell and the same taps (the common case: ~17 pixels per 0.1 m cell
      // at 3 m) are merged into the previous four triplets instead of appending new ones.
      const BilinearTap tx = taps_x_[u];
      const float wx0 = 1.0f - tx.w1;
      const float wy0 = 1.0f - ty.w1;
      const float w00 = s * wx0 * wy0, w01 = s * tx.w1 * wy0, w10 = s * wx0 * ty.w1,
                  w11 = s * tx.w1 * ty.w1;
      if (slot == run_slot && tx.i0 == run_tap) {
        Triplet* t = triplets_.data() + run_begin;
        t[0].weight += w00;
        t[1].weight += w01;
        t[2].weight += w10;
        t[3].weight += w11;
      } else {
        const int c = patches.grid_cols;
        run_slot = slot;
        run_tap = tx.i0;
        run_begin = triplets_.size();
        triplets_.push_back({slot, ty.i0 * c + tx.i0, w00});
        triplets_.push_back({slot, ty.i0 * c + tx.i1, w01});
        triplets_.push_back({slot, ty.i1 * c + tx.i0, w10});
        triplets_.push_back({slot, ty.i1 * c + tx.i1, w11});
      }
    }
  }
  stats_.source_cells = static_cast<std::int64_t>(slot_cell_.size());

  buildSourceRows(patch_count);
  blurRows(t_W_C.x(), t_W_C.y(), patch_count, out);

  // Fold each patch's 1/norm into the operator: F_new = W diag(1/|e_p|) E.
  for (std::size_t i = 0; i < final_.val.size(); ++i)
    final_.val[i] *= inverse_patch_norm_[final_.col[i]];
  stats_.operator_non_zeros = static_cast<std::int64_t>(final_.nonZeros());
  stats_.measured_cells = final_.rows;

  out.features.resize(static_cast<std::size_t>(final_.rows) * feature_dim_);
  Status product = Status::ok();
  if (config_.backend == SparseBackend::kCholmod) {
    product = cholmod_.multiply(final_, patches.data, feature_dim_, out.features.data());
  } else {
    multiplyCsr(final_, patches.data, feature_dim_, out.features.data());
  }
  // Reset the grid-sized lookups for the next frame (only the entries this frame set).
  for (std::int32_t cell : slot_cell_) slot_of_cell_[cell] = -1;
  for (std::int32_t cell : dst_cells_) dst_of_cell_[cell] = -1;
  if (!product) {
    out.clear();
    return product;
  }
  out.camera_x_m = t_W_C.x();
  out.camera_y_m = t_W_C.y();
  return Status::ok();
}

void FeatureIntegrator::addToRow(std::int32_t patch, float value) {
  if (!patch_touched_[patch]) {
    patch_touched_[patch] = 1;
    touched_.push_back(patch);
  }
  accumulator_[patch] += value;
}

void FeatureIntegrator::finishRow(SparsePatchOperator& target, double scale, bool keep) {
  for (std::int32_t p : touched_) {
    if (keep) {
      target.col.push_back(p);
      target.val.push_back(static_cast<float>(accumulator_[p] * scale));
    }
    accumulator_[p] = 0.0f;
    patch_touched_[p] = 0;
  }
  touched_.clear();
  if (keep) {
    target.row_ptr.push_back(static_cast<std::int32_t>(target.col.size()));
    ++target.rows;
  }
}

void FeatureIntegrator::buildSourceRows(int patch_count) {
  const auto n = static_cast<std::int32_t>(slot_cell_.size());
  // Rows in ascending cell order.
  row_order_.resize(n);
  std::iota(row_order_.begin(), row_order_.end(), 0);
  std::sort(row_order_.begin(), row_order_.end(),
            [&](std::int32_t a, std::int32_t b) { return slot_cell_[a] < slot_cell_[b]; });
  row_of_slot_.resize(n);
  for (std::int32_t r = 0; r < n; ++r) row_of_slot_[row_order_[r]] = r;

  // Counting sort of the pixel contributions by row (stable: pixel order within a row).
  bucket_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const Triplet& t : triplets_) ++bucket_[row_of_slot_[t.row] + 1];
  for (std::int32_t r = 0; r < n; ++r) bucket_[r + 1] += bucket_[r];
  sorted_triplets_.resize(triplets_.size());
  for (const Triplet& t : triplets_) {
    const std::int32_t r = row_of_slot_[t.row];
    sorted_triplets_[bucket_[r]++] = {r, t.patch, t.weight};
  }
  // Now bucket_[r] is the end of row r, and row r starts where row r - 1 ended.

  accumulator_.assign(patch_count, 0.0f);
  patch_touched_.assign(patch_count, 0);
  touched_.clear();
  source_.clear();
  source_.cols = patch_count;
  source_precision_.resize(n);
  std::size_t begin = 0;
  for (std::int32_t r = 0; r < n; ++r) {
    const std::size_t end = bucket_[r];
    for (std::size_t i = begin; i < end; ++i) {
      addToRow(sorted_triplets_[i].patch, sorted_triplets_[i].weight);
    }
    const std::int32_t slot = row_order_[r];
    const double sum = slot_weight_sum_[slot];
    finishRow(source_, 1.0 / sum, true);
    source_precision_[r] = static_cast<float>(sum / slot_pixel_count_[slot]);
    begin = end;
  }
}

void FeatureIntegrator::blurRows(double cam_x_m, double cam_y_m, int patch_count,
                                 CellMeasurements& out) {
  final_.clear();
  final_.cols = patch_count;
  dst_cells_.clear();
  const int n = source_.rows;
  auto pushCell = [&](std::int32_t cell, float precision) {
    const std::int32_t slot = slot_of_cell_[cell];
    out.cell_index.push_back(cell);
    out.precision.push_back(precision);
    if (slot >= 0) {  // obstacles are not blurred (OneMap): only cells hit by pixels observe them
      out.obstacle.push_back(slot_obstacle_[slot] ? 1.0f : 0.0f);
      out.obstacle_weight.push_back(source_precision_[row_of_slot_[slot]]);
    } else {
      out.obstacle.push_back(0.0f);
      out.obstacle_weight.push_back(0.0f);
    }
  };

  if (blur_half_width_ == 0) {
    final_ = source_;
    for (int row = 0; row < n; ++row) pushCell(slot_cell_[row_order_[row]], source_precision_[row]);
    return;
  }
  // Destination cells: every in-grid cell within the window of a source cell.
  const int r = blur_half_width_;
  for (int row = 0; row < n; ++row) {
    const CellIndex c = grid_.fromLinear(slot_cell_[row_order_[row]]);
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const CellIndex d{c.ix + dx, c.iy + dy};
        if (!grid_.contains(d)) continue;
        const std::int32_t linear = grid_.linear(d);
        if (dst_of_cell_[linear] >= 0) continue;
        dst_of_cell_[linear] = 1;
        dst_cells_.push_back(linear);
      }
    }
  }
  std::sort(dst_cells_.begin(), dst_cells_.end());
  for (std::int32_t linear : dst_cells_) {
    const CellIndex d = grid_.fromLinear(linear);
    const double range_m = std::hypot(grid_.centerX(d.ix) - cam_x_m, grid_.centerY(d.iy) - cam_y_m);
    const double sigma = blurSigmaCells(range_m, config_.depth_factor, grid_.cell_size_m);
    const double inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);
    // OneMap normalises by the full window's kernel sum, not by the weights that arrive: cells at
    // the edge of what was seen get a shrunken feature and precision.
    double kernel_sum = 0.0;
    for (double d2 : kernel_d2_) kernel_sum += std::exp(-d2 * inv_two_sigma2);
    double precision = 0.0;
    std::size_t tap = 0;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++tap) {
        const CellIndex s{d.ix + dx, d.iy + dy};
        if (!grid_.contains(s)) continue;
        const std::int32_t slot = slot_of_cell_[grid_.linear(s)];
        if (slot < 0) continue;
        const double a = std::exp(-kernel_d2_[tap] * inv_two_sigma2) / kernel_sum;
        if (!(a >= config_.blur_min_weight)) continue;
        const std::int32_t src_row = row_of_slot_[slot];
        precision += a * source_precision_[src_row];
        for (std::int32_t i = source_.row_ptr[src_row]; i < source_.row_ptr[src_row + 1]; ++i) {
          addToRow(source_.col[i], static_cast<float>(a * source_.val[i]));
        }
      }
    }
    const bool keep = precision > 0.0 || slot_of_cell_[linear] >= 0;
    finishRow(final_, 1.0, keep);  // a cell no kernel weight reaches (underflow) is dropped
    if (keep) pushCell(linear, static_cast<float>(precision));
  }
}

}  // namespace divnav
