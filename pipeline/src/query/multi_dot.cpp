#include "divnav/query/multi_dot.hpp"

#include <cstring>

namespace divnav {
namespace {

// GCC/Clang vector extension: 8 floats, compiled to AVX with -march supporting it, to SSE pairs or
// scalar code otherwise.
typedef float Lanes __attribute__((vector_size(32)));

inline Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline float sumLanes(Lanes v) {
  return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
}

template <int kCount>
void block(const float* f, const float* q, int dim, float* out) {
  Lanes acc[kCount] = {};
  int k = 0;
  for (; k + 8 <= dim; k += 8) {
    const Lanes x = load(f + k);
    for (int j = 0; j < kCount; ++j) acc[j] += x * load(q + j * dim + k);
  }
  for (int j = 0; j < kCount; ++j) {
    float s = sumLanes(acc[j]);
    for (int r = k; r < dim; ++r) s += f[r] * q[j * dim + r];
    out[j] = s;
  }
}

}  // namespace

void multiDot(const float* feature, const float* queries, int count, int dim, float* out) noexcept {
  int j = 0;
  for (; j + 4 <= count; j += 4) block<4>(feature, queries + j * dim, dim, out + j);
  switch (count - j) {
    case 3:
      block<3>(feature, queries + j * dim, dim, out + j);
      break;
    case 2:
      block<2>(feature, queries + j * dim, dim, out + j);
      break;
    case 1:
      block<1>(feature, queries + j * dim, dim, out + j);
      break;
    default:
      break;
  }
}

void multiDotReference(const float* feature, const float* queries, int count, int dim, float* out) {
  for (int j = 0; j < count; ++j) {
    double s = 0.0;
    for (int k = 0; k < dim; ++k) s += static_cast<double>(feature[k]) * queries[j * dim + k];
    out[j] = static_cast<float>(s);
  }
}

}  // namespace divnav
