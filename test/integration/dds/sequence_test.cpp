// Sequence views and lent caller memory (no copy, never freed by Cyclone).
#include "divnav/dds/sequence.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "divnav/dds/msg_types.hpp"

namespace divnav::dds {
namespace {

TEST(Lend, PointsTheSequenceAtCallerMemoryWithoutRelease) {
  std::vector<float> v(10, 1.0f);
  dds_sequence_float seq{};
  lend(seq, v.data(), v.size());
  EXPECT_EQ(seq._buffer, v.data());
  EXPECT_EQ(seq._length, 10u);
  EXPECT_FALSE(seq._release);
  EXPECT_EQ(view(seq).size(), 10u);
  dds_sequence_float empty{};
  EXPECT_TRUE(view(empty).empty());
  // A float16 feature vector lends its uint16 storage to the IDL's unsigned short sequence.
  const std::vector<std::uint16_t> halves(6, 0x3c00);
  decltype(divnav_msg_MapTile::features_f16) f16{};
  lend(f16, halves);
  EXPECT_EQ(view(f16).size(), 6u);
  EXPECT_EQ(view(f16)[5], 0x3c00);
}

}  // namespace
}  // namespace divnav::dds
