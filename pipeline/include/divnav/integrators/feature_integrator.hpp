#pragma once
/// @file feature_integrator.hpp
/// Turns one posed RGB-D frame and its patch embeddings into sparse per-cell measurements
/// (shared/docs/method.md section 3): pixel weights, back-projection with the full pose, the sparse
/// (cells x patches) weight operator W, the range-dependent blur, and F_new = W E.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/core/patch_grid.hpp"
#include "divnav/core/status.hpp"
#include "divnav/integrators/integration_config.hpp"
#include "divnav/integrators/pixel_weights.hpp"
#include "divnav/integrators/projection.hpp"
#include "divnav/integrators/sparse_patch_operator.hpp"
#include "divnav/map/cell_measurements.hpp"
#include "divnav/map/grid_geometry.hpp"

namespace divnav {

/// One frame as the integrator sees it. All views must stay valid during integrate().
struct FrameInput {
  DepthImageView depth;
  CameraIntrinsics intrinsics;
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();  ///< Camera to world (world z up).
  PatchGridView patches;
};

/// What happened to the pixels of the last frame.
struct IntegrationStats {
  std::int64_t pixels = 0;
  std::int64_t valid_depth_pixels = 0;  ///< Finite, > 0, <= max range.
  std::int64_t weighted_pixels = 0;     ///< Valid and s > min_pixel_weight.
  std::int64_t out_of_map_pixels = 0;   ///< Weighted but landing outside the grid.
  std::int64_t obstacle_pixels = 0;
  std::int64_t hole_pixels = 0;
  std::int64_t source_cells = 0;        ///< Cells hit by pixels.
  std::int64_t measured_cells = 0;      ///< Cells in the output (after blur).
  std::int64_t operator_non_zeros = 0;  ///< Non-zeros of the final W.
};

/// NOT thread safe (owns per-frame scratch). After the first frame of a given size, integrate()
/// does not allocate unless a frame touches more cells than any before.
class FeatureIntegrator {
 public:
  FeatureIntegrator(const GridGeometry& grid, int feature_dim, const IntegrationConfig& config);

  /// Checks a frame without integrating it: intrinsics, sizes, pose, patch grid.
  Status validate(const FrameInput& frame) const;

  /// Fills `out` (cleared first) with the frame's measurements, cells in ascending linear index.
  /// On error `out` is left empty and the error says what was wrong with the frame.
  Status integrate(const FrameInput& frame, CellMeasurements& out);

  /// The final sparse operator of the last frame (rows in out's cell order; values already divided
  /// by each patch's norm), for tests and benchmarks.
  const SparsePatchOperator& lastOperator() const noexcept { return final_; }
  const std::vector<float>& lastPixelWeights() const noexcept { return weights_; }
  const IntegrationStats& lastStats() const noexcept { return stats_; }
  const IntegrationConfig& config() const noexcept { return config_; }

 private:
  struct Triplet {
    std::int32_t row;
    std::int32_t patch;
    float weight;
  };
  void buildSourceRows(int patch_count);
  void blurRows(double cam_x_m, double cam_y_m, int patch_count, CellMeasurements& out);
  void addToRow(std::int32_t patch, float value);
  /// Appends the accumulated row, each value times `scale`, to `target` if `keep`; resets it.
  void finishRow(SparsePatchOperator& target, double scale, bool keep);

  GridGeometry grid_;
  int feature_dim_;
  IntegrationConfig config_;
  int blur_half_width_ = 0;

  PixelWeightScratch weight_scratch_;
  std::vector<float> weights_;
  std::vector<BilinearTap> taps_x_, taps_y_;  ///< Per pixel column / row.
  std::vector<Eigen::Vector3d> ray_columns_;  ///< rayColumnPart per pixel column.
  std::vector<std::int32_t> slot_of_cell_;    ///< Grid-sized, -1 between frames.
  std::vector<std::int32_t> slot_cell_;
  std::vector<double> slot_weight_sum_;
  std::vector<std::int32_t> slot_pixel_count_;
  std::vector<std::uint8_t> slot_obstacle_;
  std::vector<Triplet> triplets_;
  std::vector<std::int32_t> row_order_;  ///< Slots sorted by cell index.
  std::vector<std::int32_t> row_of_slot_;
  std::vector<std::int32_t> bucket_;  ///< Counting-sort offsets.
  std::vector<Triplet> sorted_triplets_;
  SparsePatchOperator source_;  ///< Normalised rows per source cell (row = rank).
  std::vector<float> source_precision_;
  std::vector<std::int32_t> dst_of_cell_;  ///< Grid-sized, -1 between frames (blur).
  std::vector<std::int32_t> dst_cells_;
  SparsePatchOperator final_;
  std::vector<float> accumulator_;  ///< Patch-sized dense row.
  std::vector<std::uint8_t> patch_touched_;
  std::vector<std::int32_t> touched_;
  std::vector<float> inverse_patch_norm_;
  std::vector<double> kernel_d2_;  ///< Squared offsets of the blur window.
  CholmodMultiplier cholmod_;
  IntegrationStats stats_;
};

}  // namespace divnav
