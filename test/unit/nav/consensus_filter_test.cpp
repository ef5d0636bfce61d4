#include "divnav/nav/consensus_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace divnav::nav {
namespace {

/// Reference: sort the observed values descending and take the k-th.
std::optional<float> referenceThreshold(const std::vector<float>& s,
                                        const std::vector<std::uint8_t>& o, double percent) {
  std::vector<float> v;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (o[i]) v.push_back(s[i]);
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end(), std::greater<float>());
  const auto k = std::max<std::size_t>(
      1,
      static_cast<std::size_t>(std::ceil(static_cast<double>(v.size()) * percent / 100.0 - 1e-9)));
  return v[k - 1];
}

TEST(ConsensusFilter, ThresholdMatchesASortedReference) {
  std::vector<float> scratch;
  for (int seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    const std::size_t n = 50 + seed * 37;
    std::vector<float> s(n);
    std::vector<std::uint8_t> o(n);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::bernoulli_distribution seen(0.6);
    for (std::size_t i = 0; i < n; ++i) {
      s[i] = (seed % 4 == 0) ? std::round(u(rng) * 4) / 4 : u(rng);  // Some maps with ties.
      o[i] = seen(rng);
    }
    for (double p : {1.0, 5.0, 12.5, 50.0, 100.0}) {
      const auto t = topPercentThreshold(s, o, p, scratch);
      ASSERT_TRUE(t.hasValue());
      EXPECT_EQ(*t, referenceThreshold(s, o, p)) << "seed " << seed << " p " << p;
    }
  }
}

TEST(ConsensusFilter, TopFivePercentOfObservedCells) {
  // 100 observed cells with S = 0.00 .. 0.99 (cell i has i / 100) and 50 unobserved with S = 5.
  GridGeometry grid{15, 10, 0.1};
  std::vector<float> s(150, 5.0f);
  std::vector<std::uint8_t> o(150, 0);
  for (int i = 0; i < 100; ++i) {
    s[i] = i / 100.0f;
    o[i] = 1;
  }
  ConsensusFilter filter(5.0, 150);
  ASSERT_TRUE(filter.update(s, o).isOk());
  ASSERT_TRUE(filter.threshold());
  EXPECT_FLOAT_EQ(*filter.threshold(), 0.95f);  // Top 5: 0.95 .. 0.99.
  EXPECT_TRUE(filter.accepts(true, grid.fromLinear(95), grid, s, o));
  EXPECT_TRUE(filter.accepts(true, grid.fromLinear(99), grid, s, o));
  EXPECT_FALSE(filter.accepts(true, grid.fromLinear(94), grid, s, o));
  EXPECT_FALSE(filter.accepts(false, grid.fromLinear(99), grid, s, o));  // Detector silent.
  EXPECT_FALSE(filter.accepts(true, grid.fromLinear(120), grid, s, o));  // Unobserved, S = 5.
  EXPECT_FALSE(filter.accepts(true, {15, 0}, grid, s, o));               // Outside the grid.
  ConsensusFilter one(1.0);
  ASSERT_TRUE(one.update(s, o).isOk());
  EXPECT_FLOAT_EQ(*one.threshold(), 0.99f);
  EXPECT_FALSE(passesConsensus(true, grid.fromLinear(99), grid, std::span<const float>(s).first(10),
                               o, 0.0f));
}

TEST(ConsensusFilter, NoObservedCellsMeansNothingPasses) {
  GridGeometry grid{4, 4, 0.1};
  std::vector<float> s(16, 0.5f);
  std::vector<std::uint8_t> o(16, 0);
  ConsensusFilter filter;
  ASSERT_TRUE(filter.update(s, o).isOk());
  EXPECT_FALSE(filter.threshold());
  EXPECT_FALSE(filter.accepts(true, {1, 1}, grid, s, o));
}

TEST(ConsensusFilter, BadInputIsRejectedAndScratchIsReused) {
  std::vector<float> s(100, 0.1f), scratch;
  std::vector<std::uint8_t> o(100, 1);
  scratch.reserve(100);
  const auto capacity = scratch.capacity();
  EXPECT_TRUE(topPercentThreshold(s, o, 5.0, scratch).hasValue());
  EXPECT_EQ(scratch.capacity(), capacity);
  EXPECT_EQ(topPercentThreshold(s, o, 0.0, scratch).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(topPercentThreshold(s, o, 101.0, scratch).status().code(), ErrorCode::kInvalidArgument);
  std::vector<std::uint8_t> short_o(99, 1);
  EXPECT_EQ(topPercentThreshold(s, short_o, 5.0, scratch).status().code(),
            ErrorCode::kSizeMismatch);
  s[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(topPercentThreshold(s, o, 5.0, scratch).status().code(), ErrorCode::kNonFinite);
  o[3] = 0;  // NaN in an unobserved cell does not matter.
  EXPECT_TRUE(topPercentThreshold(s, o, 5.0, scratch).hasValue());
  ConsensusFilter filter;
  std::vector<float> good(100, 0.2f);
  ASSERT_TRUE(filter.update(good, o).isOk());
  o[3] = 1;
  EXPECT_FALSE(filter.update(s, o).isOk());
  EXPECT_FLOAT_EQ(*filter.threshold(), 0.2f);  // Unchanged by the failed update.
}

}  // namespace
}  // namespace divnav::nav
