#include "divnav/map/half_float.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace divnav {
namespace {

TEST(HalfFloat, KnownValues) {
  EXPECT_EQ(floatToHalf(1.0f), 0x3c00);
  EXPECT_EQ(floatToHalf(-2.0f), 0xc000);
  EXPECT_EQ(floatToHalf(65504.0f), 0x7bff);
  EXPECT_EQ(floatToHalf(1e6f), 0x7c00);           // overflow -> inf
  EXPECT_EQ(floatToHalf(5.9604645e-8f), 0x0001);  // smallest subnormal
  EXPECT_EQ(floatToHalf(0.0f), 0x0000);
  // 1 + 2^-11 is halfway between 1 and the next half (1 + 2^-10): ties to even -> 1.
  EXPECT_EQ(floatToHalf(1.0f + 1.0f / 2048.0f), 0x3c00);
  EXPECT_EQ(floatToHalf(1.0f + 3.0f / 2048.0f), 0x3c02);
  EXPECT_FLOAT_EQ(halfToFloat(0x3555), 0.33325195f);
}

TEST(HalfFloat, EveryFiniteHalfRoundTrips) {
  for (std::uint32_t bits = 0; bits < 0x10000; ++bits) {
    const auto h = static_cast<std::uint16_t>(bits);
    const float f = halfToFloat(h);
    if (std::isnan(f)) continue;
    ASSERT_EQ(floatToHalf(f), h) << bits;
  }
}

TEST(HalfFloat, BulkMatchesScalar) {
  std::vector<float> in(37);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = std::sin(0.37f * i) * 3.0f;
  std::vector<std::uint16_t> h(in.size());
  std::vector<float> back(in.size());
  floatToHalf(in.data(), h.data(), in.size());
  halfToFloat(h.data(), back.data(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(h[i], floatToHalf(in[i]));
    EXPECT_NEAR(back[i], in[i], 2e-3);
  }
}

}  // namespace
}  // namespace divnav
