#include "divnav/runtime/clock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace divnav::runtime {
namespace {

TEST(SteadyClock, IsMonotonicAndSleepsAtLeastUntilTheDeadline) {
  SteadyClock clock;
  const std::int64_t t0 = clock.nowNs();
  ASSERT_TRUE(clock.sleepUntilNs(t0 + 2'000'000, nullptr));
  EXPECT_GE(clock.nowNs(), t0 + 2'000'000);
}

TEST(SteadyClock, StopFlagInterruptsASleep) {
  SteadyClock clock;
  std::atomic<bool> stop{true};
  // Already stopped: returns false at once instead of sleeping an hour.
  EXPECT_FALSE(clock.sleepUntilNs(clock.nowNs() + 3'600'000'000'000LL, &stop));
}

TEST(ManualClock, SleeperWakesOnlyWhenTimePassesItsDeadline) {
  ManualClock clock(100);
  std::atomic<bool> woke{false};
  std::thread sleeper([&] {
    EXPECT_TRUE(clock.sleepUntilNs(500, nullptr));
    woke.store(true);
  });
  while (clock.sleepers() == 0) std::this_thread::yield();
  clock.advanceNs(200);  // 300 < 500: still asleep
  EXPECT_EQ(clock.nowNs(), 300);
  clock.setNs(200);  // backwards: ignored
  EXPECT_EQ(clock.nowNs(), 300);
  EXPECT_FALSE(woke.load());
  clock.setNs(500);
  sleeper.join();
  EXPECT_TRUE(woke.load());
}

TEST(ManualClock, StopWakesASleeper) {
  ManualClock clock(0);
  std::atomic<bool> stop{false};
  bool result = true;
  std::thread sleeper([&] { result = clock.sleepUntilNs(1'000, &stop); });
  while (clock.sleepers() == 0) std::this_thread::yield();
  stop.store(true);
  clock.wakeAll();
  sleeper.join();
  EXPECT_FALSE(result);
  EXPECT_EQ(clock.nowNs(), 0);
}

TEST(SimulatedClock, SleepJumpsForwardNeverBack) {
  SimulatedClock clock(1'000);
  EXPECT_TRUE(clock.sleepUntilNs(5'000, nullptr));
  EXPECT_EQ(clock.nowNs(), 5'000);
  EXPECT_TRUE(clock.sleepUntilNs(2'000, nullptr));  // in the past: no change
  EXPECT_EQ(clock.nowNs(), 5'000);
  clock.advanceNs(10);
  EXPECT_EQ(clock.nowNs(), 5'010);
  clock.advanceNs(-10);  // ignored
  EXPECT_EQ(clock.nowNs(), 5'010);
  std::atomic<bool> stop{true};
  EXPECT_FALSE(clock.sleepUntilNs(9'000, &stop));
  EXPECT_EQ(clock.nowNs(), 5'010);
}

}  // namespace
}  // namespace divnav::runtime
