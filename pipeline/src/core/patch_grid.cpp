#include "divnav/core/patch_grid.hpp"

#include <cmath>
#include <string>

namespace divnav {

Status PatchGridView::validate() const {
  if (data == nullptr || grid_rows <= 0 || grid_cols <= 0 || dim <= 0) {
    return {ErrorCode::kInvalidArgument, "patch grid is empty (" + std::to_string(grid_rows) + "x" +
                                             std::to_string(grid_cols) + "x" + std::to_string(dim) +
                                             ")"};
  }
  const std::size_t n = patchCount();
  for (std::size_t p = 0; p < n; ++p) {
    const float* e = patch(p);
    double norm2 = 0.0;
    for (int k = 0; k < dim; ++k) {
      if (!std::isfinite(e[k])) {
        return {ErrorCode::kNonFinite, "patch embedding " + std::to_string(p) +
                                           " contains NaN or infinity at feature " +
                                           std::to_string(k)};
      }
      norm2 += static_cast<double>(e[k]) * e[k];
    }
    if (norm2 < 1e-12) {
      return {ErrorCode::kInvalidArgument,
              "patch embedding " + std::to_string(p) + " has zero norm (cannot be normalised)"};
    }
  }
  return Status::ok();
}

}  // namespace divnav
