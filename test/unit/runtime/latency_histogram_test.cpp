#include "divnav/runtime/latency_histogram.hpp"

#include <gtest/gtest.h>

namespace divnav::runtime {
namespace {

TEST(LatencyHistogram, BucketsAreOrderedAndEachValueLiesBelowItsUpperEdge) {
  int previous = -1;
  for (std::int64_t v = 1; v < (std::int64_t{1} << 41); v = v + v / 7 + 1) {
    const int b = LatencyHistogram::bucketOf(v);
    EXPECT_GE(b, previous) << v;
    previous = b;
    if (b < LatencyHistogram::kBuckets - 1) {
      EXPECT_LT(v, LatencyHistogram::upperEdgeNs(b)) << v;
      // 8 buckets per octave: the edge is at most 1/8 of an octave above the value.
      if (b > 0) {
        EXPECT_LE(LatencyHistogram::upperEdgeNs(b), v + v / 8 + 1) << v;
      }
    }
  }
  EXPECT_EQ(LatencyHistogram::bucketOf(0), 0);
  EXPECT_EQ(LatencyHistogram::bucketOf(-5), 0);
  EXPECT_EQ(LatencyHistogram::bucketOf(std::int64_t{1} << 45), LatencyHistogram::kBuckets - 1);
}

TEST(LatencyHistogram, QuantilesOfAKnownDistribution) {
  LatencyHistogram h;
  EXPECT_EQ(h.quantileNs(0.5), 0);  // empty
  // 90 samples of 1 ms, 9 of 10 ms, 1 of 100 ms.
  for (int i = 0; i < 90; ++i) h.record(1'000'000);
  for (int i = 0; i < 9; ++i) h.record(10'000'000);
  h.record(100'000'000);
  EXPECT_EQ(h.count(), 100u);
  const auto within = [](std::int64_t got, std::int64_t value) {
    return got > value && got <= value + value / 8 + 1;
  };
  EXPECT_TRUE(within(h.quantileNs(0.5), 1'000'000)) << h.quantileNs(0.5);
  EXPECT_TRUE(within(h.quantileNs(0.9), 1'000'000)) << h.quantileNs(0.9);
  EXPECT_TRUE(within(h.quantileNs(0.95), 10'000'000)) << h.quantileNs(0.95);
  EXPECT_TRUE(within(h.quantileNs(0.99), 10'000'000)) << h.quantileNs(0.99);
  EXPECT_TRUE(within(h.quantileNs(1.0), 100'000'000)) << h.quantileNs(1.0);
}

}  // namespace
}  // namespace divnav::runtime
