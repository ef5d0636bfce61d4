#include "divnav/integrators/sliding_window_extremum.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>

namespace divnav {
namespace {

template <Extremum kOp>
inline float pick(float a, float b) {
  if constexpr (kOp == Extremum::kMin) {
    return b < a ? b : a;
  } else {
    return b > a ? b : a;
  }
}

template <Extremum kOp>
constexpr float neutral() {
  return kOp == Extremum::kMin ? std::numeric_limits<float>::infinity()
                               : -std::numeric_limits<float>::infinity();
}

/// The padded length: n + 2r rounded up to a multiple of the window k.
inline int paddedLength(int n, int k) {
  const int r = k / 2;
  return (n + 2 * r + k - 1) / k * k;
}

/// 1D pass over `n` lanes-wide elements: element i of the line is line[i * lanes .. + lanes).
/// Lanes = 1 for a row, = width for the vertical pass over whole rows.
template <Extremum kOp>
void pass(const float* in, int n, int lanes, std::ptrdiff_t in_stride, int k,
          SlidingWindowScratch& s, float* out, std::ptrdiff_t out_stride) {
  const int r = k / 2;
  const int len = paddedLength(n, k);
  const std::size_t total = static_cast<std::size_t>(len) * lanes;
  s.padded.resize(total);
  s.prefix.resize(total);
  s.suffix.resize(total);
  float* p = s.padded.data();
  for (int i = 0; i < len; ++i) {
    const int src = i - r;
    float* dst = p + static_cast<std::size_t>(i) * lanes;
    if (src >= 0 && src < n) {
      const float* row = in + src * in_stride;
      std::copy(row, row + lanes, dst);
    } else {
      std::fill(dst, dst + lanes, neutral<kOp>());
    }
  }
  float* g = s.prefix.data();
  float* h = s.suffix.data();
  for (int block = 0; block < len; block += k) {
    std::copy(p + static_cast<std::size_t>(block) * lanes,
              p + static_cast<std::size_t>(block + 1) * lanes,
              g + static_cast<std::size_t>(block) * lanes);
    for (int i = block + 1; i < block + k; ++i) {
      const float* prev = g + static_cast<std::size_t>(i - 1) * lanes;
      const float* cur = p + static_cast<std::size_t>(i) * lanes;
      float* dst = g + static_cast<std::size_t>(i) * lanes;
      for (int l = 0; l < lanes; ++l) dst[l] = pick<kOp>(prev[l], cur[l]);
    }
    const int last = block + k - 1;
    std::copy(p + static_cast<std::size_t>(last) * lanes,
              p + static_cast<std::size_t>(last + 1) * lanes,
              h + static_cast<std::size_t>(last) * lanes);
    for (int i = last - 1; i >= block; --i) {
      const float* next = h + static_cast<std::size_t>(i + 1) * lanes;
      const float* cur = p + static_cast<std::size_t>(i) * lanes;
      float* dst = h + static_cast<std::size_t>(i) * lanes;
      for (int l = 0; l < lanes; ++l) dst[l] = pick<kOp>(next[l], cur[l]);
    }
  }
  // Window [i, i + k - 1] of the padded line = [i - r, i + r] of the original.
  for (int i = 0; i < n; ++i) {
    const float* a = h + static_cast<std::size_t>(i) * lanes;
    const float* b = g + static_cast<std::size_t>(i + k - 1) * lanes;
    float* dst = out + i * out_stride;
    for (int l = 0; l < lanes; ++l) dst[l] = pick<kOp>(a[l], b[l]);
  }
}

template <Extremum kOp>
void filter(const float* in, int w, int hgt, int k, SlidingWindowScratch& s, float* out) {
  s.horizontal.resize(static_cast<std::size_t>(w) * hgt);
  // Horizontal: each row is a line of single elements; the scratch holds one padded row.
  for (int v = 0; v < hgt; ++v) {
    pass<kOp>(in + static_cast<std::size_t>(v) * w, w, 1, 1, k, s,
              s.horizontal.data() + static_cast<std::size_t>(v) * w, 1);
  }
  // Vertical: the image is a line of rows (lanes = width).
  pass<kOp>(s.horizontal.data(), hgt, w, w, k, s, out, w);
}

}  // namespace

void slidingWindowExtremum(const float* in, int width, int height, int window, Extremum op,
                           SlidingWindowScratch& scratch, float* out) {
  if (op == Extremum::kMin) {
    filter<Extremum::kMin>(in, width, height, window, scratch, out);
  } else {
    filter<Extremum::kMax>(in, width, height, window, scratch, out);
  }
}

void slidingWindowExtremumReference(const float* in, int width, int height, int window, Extremum op,
                                    float* out) {
  const int r = window / 2;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      float best = in[static_cast<std::size_t>(v) * width + u];
      for (int dv = -r; dv <= r; ++dv) {
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= width || vv >= height) continue;
          const float x = in[static_cast<std::size_t>(vv) * width + uu];
          best = op == Extremum::kMin ? std::min(best, x) : std::max(best, x);
        }
      }
      out[static_cast<std::size_t>(v) * width + u] = best;
    }
  }
}

}  // namespace divnav
