#include "divnav/runtime/tick_trace.hpp"

#include <gtest/gtest.h>

namespace divnav::runtime {
namespace {

TEST(TickTrace, KeepsTheNewestEntriesOldestFirstAndFindsAFrame) {
  TickTrace trace;
  EXPECT_TRUE(trace.entries().empty());
  EXPECT_EQ(trace.find(1), nullptr);
  trace.record(1, 100, 150);
  trace.record(2, 200, 260);
  ASSERT_NE(trace.find(2), nullptr);
  EXPECT_EQ(trace.find(2)->start_ns, 200);
  EXPECT_EQ(trace.find(2)->end_ns, 260);
  // Past the capacity the oldest go: frame 1 and 2 are overwritten, the order stays oldest first.
  for (std::uint64_t k = 3; k < 3 + TickTrace::kCapacity; ++k) {
    trace.record(k, static_cast<std::int64_t>(k) * 10, static_cast<std::int64_t>(k) * 10 + 5);
  }
  EXPECT_EQ(trace.recorded(), TickTrace::kCapacity + 2);
  const auto entries = trace.entries();
  ASSERT_EQ(entries.size(), TickTrace::kCapacity);
  EXPECT_EQ(entries.front().source_seq, 3u);
  EXPECT_EQ(entries.back().source_seq, 2 + TickTrace::kCapacity);
  EXPECT_EQ(trace.find(1), nullptr);
  EXPECT_EQ(trace.find(2), nullptr);
  ASSERT_NE(trace.find(3), nullptr);
  EXPECT_EQ(trace.find(3)->end_ns, 35);
}

}  // namespace
}  // namespace divnav::runtime
