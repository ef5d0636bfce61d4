#pragma once
/// @file colour_patch_encoder.hpp
/// A STAND-IN patch encoder for running the map on real RGB-D data when no vision-language model is
/// available (none can be had on these machines, see shared/docs/perception-notes.md). It is NOT a
/// vision-language model: each patch's colour and texture statistics (mean and spread of R, G, B,
/// mean gradient, brightness) are lifted to `dim` dimensions by a fixed seeded random projection
/// and L2-normalised. Similar-looking patches get similar embeddings; text queries mean nothing to
/// it.

#include <cstdint>
#include <vector>

#include "divnav/perception/patch_encoder.hpp"

namespace divnav {

class ColourPatchEncoder final : public PatchEncoder {
 public:
  ColourPatchEncoder(int grid_rows = 24, int grid_cols = 24, int dim = 768, std::uint64_t seed = 7);

  int dim() const noexcept override { return dim_; }
  int gridRows() const noexcept override { return rows_; }
  int gridCols() const noexcept override { return cols_; }
  /// kInvalidArgument for an empty image or one smaller than the patch grid. NOT thread safe.
  Status encode(const EncoderInput& input, PatchGrid& out) override;

  static constexpr int kStatistics = 9;

 private:
  int rows_, cols_, dim_;
  std::vector<float> projection_;  ///< dim x kStatistics, row-major.
  std::vector<float> stats_;
};

}  // namespace divnav
