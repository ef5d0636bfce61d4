#include "divnav/runtime/stage_health.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace divnav::runtime {
namespace {

TEST(StageHealth, CountsFromTwoThreadsAddUp) {
  StageHealth health;
  health.setPeriodNs(625'000'000);
  std::thread receive([&] {
    for (int i = 0; i < 10'000; ++i) {
      health.addDropped(1);
      if (i % 10 == 0) health.addRejected(1);
    }
  });
  for (int i = 0; i < 100; ++i) health.recordTick(i == 50 ? 900 : 10);
  receive.join();
  const StageHealthSnapshot s = health.snapshot();
  EXPECT_EQ(s.period_ns, 625'000'000);
  EXPECT_EQ(s.ticks, 100u);
  EXPECT_EQ(s.dropped, 10'000u);
  EXPECT_EQ(s.rejected, 1'000u);
  EXPECT_EQ(s.max_processing_ns, 900);
  EXPECT_EQ(s.last_processing_ns, 10);
  EXPECT_EQ(s.overruns, 0u);
}

}  // namespace
}  // namespace divnav::runtime
