#pragma once
/// @file multi_dot.hpp
/// Dot products of one feature vector with several queries, reading the feature once (the full
/// similarity pass is memory-bound: every feature byte should cross the memory bus once).

namespace divnav {

/// out[j] = sum_k feature[k] * queries[j * dim + k] for j < count. Accumulates in 8 float lanes
/// per query, then sums the lanes (so the rounding differs from a sequential sum; exact for
/// integer-valued inputs). No allocation.
void multiDot(const float* feature, const float* queries, int count, int dim, float* out) noexcept;

/// Sequential double-precision reference.
void multiDotReference(const float* feature, const float* queries, int count, int dim, float* out);

}  // namespace divnav
