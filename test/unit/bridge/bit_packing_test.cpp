// The 8-cells-a-step bit kernels against their cell-by-cell references: equal on every length
// from 0 to 100 and on a 600 x 600 layer, for random, all-zero and all-one patterns; a value
// other than 0/1 anywhere (in a whole word or in the tail) is refused by both.
#include "divnav/bridge/bit_packing.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace divnav::bridge {
namespace {

std::vector<std::uint8_t> layer(std::size_t n, std::mt19937& rng, int pattern) {
  std::vector<std::uint8_t> v(n);
  std::bernoulli_distribution coin(0.3);
  for (auto& c : v) c = pattern == 0 ? 0 : pattern == 1 ? 1 : static_cast<std::uint8_t>(coin(rng));
  return v;
}

TEST(BitPacking, TheFastKernelsEqualTheReferencesOnEveryLengthAndPattern) {
  std::mt19937 rng(7);
  std::vector<std::size_t> lengths;
  for (std::size_t n = 0; n <= 100; ++n) lengths.push_back(n);
  lengths.push_back(600 * 600);
  lengths.push_back(1200 * 1200 + 3);
  for (std::size_t n : lengths) {
    for (int pattern = 0; pattern < 3; ++pattern) {
      const auto cells = layer(n, rng, pattern);
      std::vector<std::uint8_t> fast(packedBytes(n), 0xAB), ref(packedBytes(n), 0xCD);
      ASSERT_TRUE(packBits(cells, fast));
      ASSERT_TRUE(packBitsReference(cells, ref));
      ASSERT_EQ(fast, ref) << "n " << n << " pattern " << pattern;
      if (n % 8 != 0) {
        EXPECT_EQ(fast.back() >> (n % 8), 0) << "padding bits set, n " << n;
      }
      std::vector<std::uint8_t> back(n, 9), back_ref(n, 8);
      unpackBits(fast, back);
      unpackBitsReference(ref, back_ref);
      ASSERT_EQ(back, cells) << "n " << n;
      ASSERT_EQ(back_ref, cells) << "n " << n;
    }
  }
}

TEST(BitPacking, AValueOtherThanZeroOrOneIsRefusedInAWordAndInTheTail) {
  std::mt19937 rng(3);
  for (std::size_t at : {0u, 5u, 7u, 8u, 63u, 64u, 66u}) {
    auto cells = layer(67, rng, 2);  // 8 whole words and a 3-cell tail
    cells[at] = 2;
    std::vector<std::uint8_t> bits(packedBytes(cells.size()));
    EXPECT_FALSE(packBits(cells, bits)) << at;
    EXPECT_FALSE(packBitsReference(cells, bits)) << at;
    cells[at] = 0x81;  // low bit 1, high bit set
    EXPECT_FALSE(packBits(cells, bits)) << at;
  }
}

}  // namespace
}  // namespace divnav::bridge
