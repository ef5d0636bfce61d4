#pragma once
/// @file patch_grid.hpp
/// Non-owning view of an image's patch embeddings (the vision-language features).

#include <cstddef>

#include "divnav/core/status.hpp"

namespace divnav {

/// grid_rows x grid_cols patches covering the whole image, each a feature vector of `dim` floats.
/// Layout: row-major over patches, features contiguous: data[(r * grid_cols + c) * dim + k].
/// Patch (r, c) is centred at pixel ((c + 0.5) * W / grid_cols - 0.5, (r + 0.5) * H / grid_rows -
/// 0.5), the convention of bilinear upsampling with align_corners=false.
struct PatchGridView {
  const float* data = nullptr;
  int grid_rows = 0;
  int grid_cols = 0;
  int dim = 0;

  std::size_t patchCount() const noexcept {
    return static_cast<std::size_t>(grid_rows) * static_cast<std::size_t>(grid_cols);
  }
  const float* patch(std::size_t index) const noexcept {
    return data + index * static_cast<std::size_t>(dim);
  }

  /// ok, or why the grid is unusable: empty, a non-finite value, or a zero-norm patch.
  Status validate() const;
};

}  // namespace divnav
