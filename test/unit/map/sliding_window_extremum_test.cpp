#include "divnav/integrators/sliding_window_extremum.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

class SlidingWindowSweep : public ::testing::TestWithParam<std::tuple<int, int, int>> {};

TEST_P(SlidingWindowSweep, EqualsReferenceExactly) {
  const auto [w, h, window] = GetParam();
  std::vector<float> in(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = testing::hashUniform(i * 13 + w);
  SlidingWindowScratch scratch;
  for (Extremum op : {Extremum::kMin, Extremum::kMax}) {
    std::vector<float> fast(in.size()), ref(in.size());
    slidingWindowExtremum(in.data(), w, h, window, op, scratch, fast.data());
    slidingWindowExtremumReference(in.data(), w, h, window, op, ref.data());
    ASSERT_EQ(fast, ref);
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, SlidingWindowSweep,
                         ::testing::Values(std::tuple{1, 1, 1}, std::tuple{1, 7, 3},
                                           std::tuple{9, 1, 11}, std::tuple{5, 4, 11},
                                           std::tuple{64, 48, 11}, std::tuple{97, 61, 11},
                                           std::tuple{30, 30, 1}, std::tuple{31, 17, 5}));

TEST(SlidingWindow, ByHand) {
  const std::vector<float> in{5, 1, 4, 2, 8, 7, 3};
  std::vector<float> out(7);
  SlidingWindowScratch scratch;
  slidingWindowExtremum(in.data(), 7, 1, 3, Extremum::kMin, scratch, out.data());
  EXPECT_EQ(out, (std::vector<float>{1, 1, 1, 2, 2, 3, 3}));
  slidingWindowExtremum(in.data(), 7, 1, 3, Extremum::kMax, scratch, out.data());
  EXPECT_EQ(out, (std::vector<float>{5, 5, 4, 8, 8, 8, 7}));
}

}  // namespace
}  // namespace divnav
