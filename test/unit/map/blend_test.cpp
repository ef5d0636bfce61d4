#include "divnav/query/blend.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

TEST(Blend, ByHand) {
  const float v[] = {0.2f, 0.8f, 0.5f};
  EXPECT_FLOAT_EQ(blendCell(v, 3, 0.9f), 0.9f * 0.2f + 0.1f * 0.8f);
  EXPECT_FLOAT_EQ(blendCell(v, 1, 0.9f), 0.2f);
  EXPECT_FLOAT_EQ(blendCell(v, 3, 1.0f), 0.2f);  // pure intersection
  EXPECT_FLOAT_EQ(blendCell(v, 3, 0.0f), 0.8f);  // pure max
}

TEST(Blend, OptimisedEqualsReferenceBitwise) {
  for (int count : {1, 2, 3, 5}) {
    const std::size_t n = 5000;  // not a multiple of the chunk size
    std::vector<std::vector<float>> maps(count, std::vector<float>(n));
    std::vector<const float*> ptrs;
    for (int i = 0; i < count; ++i) {
      for (std::size_t c = 0; c < n; ++c) maps[i][c] = testing::hashUniform(i * n + c);
      ptrs.push_back(maps[i].data());
    }
    std::vector<float> fast(n), ref(n), cells(n);
    blendMinMax(ptrs.data(), count, n, 0.9f, fast.data());
    blendMinMaxReference(ptrs.data(), count, n, 0.9f, ref.data());
    std::vector<int> all(n);
    for (std::size_t c = 0; c < n; ++c) all[c] = static_cast<int>(c);
    blendMinMaxCells(ptrs.data(), count, all.data(), n, 0.9f, cells.data());
    EXPECT_EQ(fast, ref);
    EXPECT_EQ(cells, ref);
  }
}

}  // namespace
}  // namespace divnav
