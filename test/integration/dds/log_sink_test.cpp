// The rate limit of Cyclone's log lines (stages/dds/log_sink.hpp): per call site, the first
// kLogBurst lines, then one per kLogQuietNs with the count of those held back.
#include <gtest/gtest.h>

#include "divnav/dds/log_sink.hpp"

namespace divnav::dds {
namespace {

TEST(CycloneLogRateLimit, PrintsABurstThenOneLinePerQuietPeriodWithTheHeldCount) {
  const std::uint64_t site = 0x5eed0001;
  std::int64_t t = 1'000'000'000'000;
  std::uint64_t held = 99;
  int printed = 0;
  for (int i = 0; i < 1000; ++i) {
    held = 99;
    if (rateLimitAllows(site, t + i * 1'000'000, &held)) {
      ++printed;
      EXPECT_EQ(held, 0u) << "line " << i;
    }
  }
  EXPECT_EQ(printed, static_cast<int>(kLogBurst));
  // After the quiet period the next line is printed and says how many were held back.
  held = 0;
  ASSERT_TRUE(rateLimitAllows(site, t + kLogQuietNs + 1'000'000'000, &held));
  EXPECT_EQ(held, 1000u - kLogBurst);
  EXPECT_FALSE(rateLimitAllows(site, t + kLogQuietNs + 1'000'000'001, &held));
}

TEST(CycloneLogRateLimit, CallSitesAreLimitedApart) {
  const std::int64_t t = 2'000'000'000'000;
  for (std::uint64_t i = 0; i < kLogBurst; ++i) {
    EXPECT_TRUE(rateLimitAllows(0x5eed0002, t, nullptr));
  }
  EXPECT_FALSE(rateLimitAllows(0x5eed0002, t, nullptr));
  EXPECT_TRUE(rateLimitAllows(0x5eed0003, t, nullptr));  // another site: its own burst
}

}  // namespace
}  // namespace divnav::dds
