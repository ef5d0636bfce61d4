#include "divnav/runtime/wake_signal.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "divnav/runtime/clock.hpp"

namespace divnav::runtime {
namespace {

TEST(WakeSignal, TimesOutWithoutAnEvent) {
  WakeSignal w;
  const std::uint32_t seen = w.current();
  EXPECT_FALSE(w.waitChangedUntilNs(seen, monotonicNowNs() + 2'000'000, nullptr));
  EXPECT_EQ(w.current(), seen);
}

TEST(WakeSignal, AnEventBeforeTheWaitReturnsAtOnce) {
  WakeSignal w;
  const std::uint32_t seen = w.current();
  w.notify();
  // A deadline an hour away: only the event can end this wait.
  EXPECT_TRUE(w.waitChangedUntilNs(seen, monotonicNowNs() + 3'600'000'000'000LL, nullptr));
}

TEST(WakeSignal, EveryEventOfAProducerThreadIsSeenWithItsData) {
  // The consumer waits for each of 2000 events in turn; each carries a value written before
  // notify(), which the consumer must see once the wait returns (release -> acquire).
  WakeSignal w;
  std::atomic<int> acked{0};
  int value = 0;
  constexpr int kEvents = 2000;
  // Read before the producer starts: read after, it may already include event 1, and the wait
  // for a change would wait for an event that only comes after the ack (this hung once).
  std::uint32_t seen = w.current();
  std::thread producer([&] {
    for (int i = 1; i <= kEvents; ++i) {
      while (acked.load(std::memory_order_acquire) < i - 1) std::this_thread::yield();
      value = i;
      w.notify();
    }
  });
  int missed = 0;
  for (int i = 1; i <= kEvents; ++i) {
    // Ten seconds: only a lost event (a bug) runs out, and then the test fails, not hangs.
    if (!w.waitChangedUntilNs(seen, monotonicNowNs() + 10'000'000'000LL, nullptr)) {
      missed = i;
      acked.store(kEvents, std::memory_order_release);  // let the producer finish
      break;
    }
    seen = w.current();
    EXPECT_EQ(value, i);
    acked.store(i, std::memory_order_release);
  }
  producer.join();
  EXPECT_EQ(missed, 0) << "event " << missed << " was never seen";
}

}  // namespace
}  // namespace divnav::runtime
