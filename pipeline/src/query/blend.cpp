#include "divnav/query/blend.hpp"

#include <algorithm>

namespace divnav {

void blendMinMax(const float* const* maps, int count, std::size_t n, float alpha,
                 float* out) noexcept {
  if (count == 1) {
    std::copy_n(maps[0], n, out);
    return;
  }
  // Two passes over out: min into out, then the blend with the running max (cache-friendly chunks).
  constexpr std::size_t kChunk = 1024;
  float hi[kChunk];
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    const std::size_t len = std::min(kChunk, n - begin);
    float* o = out + begin;
    const float* m0 = maps[0] + begin;
    for (std::size_t c = 0; c < len; ++c) {
      o[c] = m0[c];
      hi[c] = m0[c];
    }
    for (int i = 1; i < count; ++i) {
      const float* m = maps[i] + begin;
      for (std::size_t c = 0; c < len; ++c) {
        o[c] = m[c] < o[c] ? m[c] : o[c];
        hi[c] = m[c] > hi[c] ? m[c] : hi[c];
      }
    }
    const float beta = 1.0f - alpha;
    for (std::size_t c = 0; c < len; ++c) o[c] = alpha * o[c] + beta * hi[c];
  }
}

void blendMinMaxCells(const float* const* maps, int count, const int* cells, std::size_t n_cells,
                      float alpha, float* out) noexcept {
  float values[64];
  const int used = std::min(count, 64);
  for (std::size_t k = 0; k < n_cells; ++k) {
    const int c = cells[k];
    for (int i = 0; i < used; ++i) values[i] = maps[i][c];
    out[c] = blendCell(values, used, alpha);
  }
}

void blendMinMaxReference(const float* const* maps, int count, std::size_t n, float alpha,
                          float* out) {
  for (std::size_t c = 0; c < n; ++c) {
    if (count == 1) {
      out[c] = maps[0][c];
      continue;
    }
    float lo = maps[0][c];
    float hi = maps[0][c];
    for (int i = 1; i < count; ++i) {
      lo = std::min(lo, maps[i][c]);
      hi = std::max(hi, maps[i][c]);
    }
    out[c] = alpha * lo + (1.0f - alpha) * hi;
  }
}

}  // namespace divnav
