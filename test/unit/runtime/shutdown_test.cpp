#include "divnav/runtime/shutdown.hpp"

#include <gtest/gtest.h>

#include <csignal>

namespace divnav::runtime {
namespace {

TEST(Shutdown, SigtermAndSigintSetTheFlagAndRecordTheSignal) {
  ASSERT_TRUE(installShutdownHandlers());
  resetShutdownForTesting();
  EXPECT_FALSE(shutdownRequested());
  EXPECT_EQ(shutdownSignal(), 0);
  ASSERT_EQ(std::raise(SIGTERM), 0);  // the handler runs before raise returns (same thread)
  EXPECT_TRUE(shutdownRequested());
  EXPECT_TRUE(shutdownFlag().load());
  EXPECT_EQ(shutdownSignal(), SIGTERM);
  resetShutdownForTesting();
  EXPECT_FALSE(shutdownRequested());
  ASSERT_EQ(std::raise(SIGINT), 0);
  EXPECT_TRUE(shutdownRequested());
  EXPECT_EQ(shutdownSignal(), SIGINT);
  resetShutdownForTesting();
}

TEST(Shutdown, RequestFromCodeSetsTheFlagWithoutASignal) {
  resetShutdownForTesting();
  requestShutdown();
  EXPECT_TRUE(shutdownRequested());
  EXPECT_EQ(shutdownSignal(), 0);
  resetShutdownForTesting();
}

}  // namespace
}  // namespace divnav::runtime
