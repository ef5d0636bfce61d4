// Host ids and the shared clock (runtime/host_clock.hpp).
#include "divnav/runtime/host_clock.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "divnav/runtime/clock.hpp"

namespace divnav::runtime {
namespace {

TEST(HostClock, HostIdsAndTheMonotonicToWallConversion) {
  EXPECT_EQ(hostIdOf("robot"), hostIdOf("robot"));
  EXPECT_NE(hostIdOf("robot"), hostIdOf("offboard"));
  EXPECT_NE(hostIdOf(""), 0u);
  setLocalHost("robot");
  EXPECT_EQ(localHostId(), hostIdOf("robot"));
  setLocalHost("");
  EXPECT_EQ(localHostId(), 0u);
  // Now on the monotonic clock is now on the wall clock (both read within microseconds; 1 s is
  // a correctness bound, not a speed one).
  const std::int64_t converted = monotonicToWallNs(monotonicNowNs());
  EXPECT_LT(std::llabs(converted - wallNowNs()), 1'000'000'000);
  // A stamp 2 s ago stays 2 s ago.
  const std::int64_t then = monotonicToWallNs(monotonicNowNs() - 2'000'000'000);
  EXPECT_NEAR(static_cast<double>(wallNowNs() - then), 2e9, 1e9);
}

}  // namespace
}  // namespace divnav::runtime
