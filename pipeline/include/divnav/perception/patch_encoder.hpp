#pragma once
/// @file patch_encoder.hpp
/// Interface of an image encoder producing a grid of unit patch embeddings (SED/CLIP backbone on a
/// real robot: 24x24 x 768; the simulated encoder in simulation). Grid size and dim come from it.

#include <vector>

#include "divnav/core/patch_grid.hpp"
#include "divnav/perception/encoder_input.hpp"

namespace divnav {

/// Owning patch grid; `view()` gives the PatchGridView the map integrates.
struct PatchGrid {
  std::vector<float> data;  ///< grid_rows * grid_cols * dim, layout as PatchGridView.
  int grid_rows = 0;
  int grid_cols = 0;
  int dim = 0;
  PatchGridView view() const { return {data.data(), grid_rows, grid_cols, dim}; }
};

class PatchEncoder {
 public:
  virtual ~PatchEncoder() = default;
  virtual int dim() const noexcept = 0;
  virtual int gridRows() const noexcept = 0;
  virtual int gridCols() const noexcept = 0;
  /// Encodes one frame into `out` (resized by the callee on first use, reused after).
  /// NOT thread safe unless the implementation says so.
  virtual Status encode(const EncoderInput& input, PatchGrid& out) = 0;
};

}  // namespace divnav
