#pragma once
/// @file blend.hpp
/// Intersection and blending of similarity maps (paper eq. 1):
///   S_int = min_i S_i,  S_comb = alpha * S_int + (1 - alpha) * max_i S_i.
/// With one query S_comb is S_0 exactly (copied, not recomputed, so it is bitwise equal).

#include <cstddef>

namespace divnav {

inline constexpr float kDefaultBlendAlpha = 0.9f;

/// Blend of `count` values of one cell.
inline float blendCell(const float* values, int count, float alpha) noexcept {
  if (count == 1) return values[0];
  float lo = values[0];
  float hi = values[0];
  for (int i = 1; i < count; ++i) {
    lo = values[i] < lo ? values[i] : lo;
    hi = values[i] > hi ? values[i] : hi;
  }
  return alpha * lo + (1.0f - alpha) * hi;
}

/// out[c] = blend of maps[0][c] .. maps[count-1][c] for c in [0, n). Vectorisable; no allocation.
/// @pre count >= 1, every maps[i] and out have n floats. out may alias none of the inputs.
void blendMinMax(const float* const* maps, int count, std::size_t n, float alpha,
                 float* out) noexcept;

/// Same over an explicit list of cell indices (incremental blending).
void blendMinMaxCells(const float* const* maps, int count, const int* cells, std::size_t n_cells,
                      float alpha, float* out) noexcept;

/// Scalar reference of blendMinMax.
void blendMinMaxReference(const float* const* maps, int count, std::size_t n, float alpha,
                          float* out);

}  // namespace divnav
