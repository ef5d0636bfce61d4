#include "divnav/runtime/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <thread>

namespace divnav::runtime {
namespace {

TEST(SpscRing, EmptyRingRefusesPop) {
  SpscRing<int, 4> ring;
  int out = -1;
  EXPECT_TRUE(ring.empty());
  EXPECT_FALSE(ring.tryPop(out));
  EXPECT_EQ(out, -1);
  EXPECT_EQ(ring.sizeApprox(), 0u);
}

TEST(SpscRing, FullRingRefusesPushAndKeepsContents) {
  SpscRing<int, 3> ring;
  EXPECT_TRUE(ring.tryPush(1));
  EXPECT_TRUE(ring.tryPush(2));
  EXPECT_TRUE(ring.tryPush(3));
  EXPECT_FALSE(ring.tryPush(4));
  EXPECT_EQ(ring.sizeApprox(), 3u);
  int out = 0;
  for (int expected : {1, 2, 3}) {
    ASSERT_TRUE(ring.tryPop(out));
    EXPECT_EQ(out, expected);
  }
  EXPECT_FALSE(ring.tryPop(out));
}

TEST(SpscRing, CapacityOneAlternates) {
  SpscRing<int, 1> ring;
  static_assert(SpscRing<int, 1>::capacity() == 1);
  int out = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(ring.tryPush(i));
    EXPECT_FALSE(ring.tryPush(100 + i));
    ASSERT_TRUE(ring.tryPop(out));
    EXPECT_EQ(out, i);
    EXPECT_FALSE(ring.tryPop(out));
  }
}

TEST(SpscRing, FifoOrderAcrossManyWrapArounds) {
  SpscRing<std::uint64_t, 5> ring;
  std::uint64_t next_in = 0;
  std::uint64_t next_out = 0;
  // Push 3, pop 2 repeatedly: indices wrap the 5 slots many times at varying fill levels.
  for (int round = 0; round < 1000; ++round) {
    for (int k = 0; k < 3; ++k) {
      if (ring.tryPush(next_in)) ++next_in;
    }
    for (int k = 0; k < 2; ++k) {
      std::uint64_t out = 0;
      if (ring.tryPop(out)) {
        ASSERT_EQ(out, next_out);
        ++next_out;
      }
    }
  }
  std::uint64_t out = 0;
  while (ring.tryPop(out)) {
    ASSERT_EQ(out, next_out);
    ++next_out;
  }
  EXPECT_EQ(next_out, next_in);
  EXPECT_GT(next_in, 1000u);
}

struct Item {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 7> payload{};  // payload[k] = seq * 31 + k: a torn copy shows
};

TEST(SpscRing, TwoThreadsDeliverEveryItemInOrderUntorn) {
  constexpr std::uint64_t kItems = 200'000;
  SpscRing<Item, 64> ring;
  std::uint64_t producer_checksum = 0;
  std::thread producer([&] {
    for (std::uint64_t seq = 1; seq <= kItems;) {
      Item item;
      item.seq = seq;
      for (std::size_t k = 0; k < item.payload.size(); ++k) item.payload[k] = seq * 31 + k;
      if (ring.tryPush(item)) {
        producer_checksum += seq;
        ++seq;
      } else {
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected_seq = 1;
  std::uint64_t consumer_checksum = 0;
  std::uint64_t torn = 0;
  std::uint64_t out_of_order = 0;
  while (expected_seq <= kItems) {
    Item item;
    if (!ring.tryPop(item)) {
      std::this_thread::yield();
      continue;
    }
    if (item.seq != expected_seq) ++out_of_order;
    for (std::size_t k = 0; k < item.payload.size(); ++k) {
      if (item.payload[k] != item.seq * 31 + k) {
        ++torn;
        break;
      }
    }
    consumer_checksum += item.seq;
    expected_seq = item.seq + 1;
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(consumer_checksum, producer_checksum);
  EXPECT_EQ(consumer_checksum, kItems * (kItems + 1) / 2);
  Item left;
  EXPECT_FALSE(ring.tryPop(left));
}

}  // namespace
}  // namespace divnav::runtime
