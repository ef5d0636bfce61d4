#include "divnav/runtime/fixed_rate_scheduler.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/stage_health.hpp"
#include "divnav/runtime/wake_signal.hpp"

namespace divnav::runtime {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(SchedulerConfig, DefaultIs625MsAndValid) {
  SchedulerConfig config;
  EXPECT_EQ(config.period_ns, 625 * kMs);
  EXPECT_EQ(config.phase_ns, 0);
  EXPECT_TRUE(config.validate().isOk());
}

TEST(SchedulerConfig, RejectsBadPeriodAndPhase) {
  EXPECT_FALSE((SchedulerConfig{0, 0}).validate().isOk());
  EXPECT_FALSE((SchedulerConfig{-625 * kMs, 0}).validate().isOk());
  EXPECT_FALSE((SchedulerConfig{625 * kMs, -1}).validate().isOk());
  EXPECT_FALSE((SchedulerConfig{625 * kMs, 625 * kMs}).validate().isOk());
  const Status s = (SchedulerConfig{625 * kMs, 700 * kMs}).validate();
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(s.message().find("phase"), std::string::npos);
}

TEST(FixedRateScheduler, TicksOnThePeriodGridFromTheFirstGridPointOnward) {
  SimulatedClock clock(1'000 * kMs);  // not a grid point of the 625 ms period
  FixedRateScheduler scheduler(clock, SchedulerConfig{});
  std::vector<std::int64_t> scheduled;
  std::vector<std::uint64_t> index;
  for (int i = 0; i < 5; ++i) {
    auto tick = scheduler.waitNextTick(nullptr);
    ASSERT_TRUE(tick.has_value());
    scheduled.push_back(tick->scheduled_ns);
    index.push_back(tick->index);
    EXPECT_EQ(tick->woke_ns, tick->scheduled_ns);  // the simulated clock wakes exactly on time
    EXPECT_EQ(tick->skipped_before, 0u);
    scheduler.finishTick();
  }
  // First grid point >= 1000 ms is 1250 ms (k = 2).
  EXPECT_EQ(scheduled, (std::vector<std::int64_t>{1250 * kMs, 1875 * kMs, 2500 * kMs, 3125 * kMs,
                                                  3750 * kMs}));
  EXPECT_EQ(index, (std::vector<std::uint64_t>{2, 3, 4, 5, 6}));
  EXPECT_EQ(scheduler.overruns(), 0u);
  EXPECT_EQ(scheduler.skipped(), 0u);
}

TEST(FixedRateScheduler, PhaseShiftsTheGrid) {
  SimulatedClock clock(0);
  FixedRateScheduler a(clock, SchedulerConfig{625 * kMs, 0});
  SimulatedClock clock_b(0);
  FixedRateScheduler b(clock_b, SchedulerConfig{625 * kMs, 200 * kMs});
  for (int i = 0; i < 4; ++i) {
    auto ta = a.waitNextTick(nullptr);
    auto tb = b.waitNextTick(nullptr);
    ASSERT_TRUE(ta && tb);
    EXPECT_EQ(ta->scheduled_ns, i * 625 * kMs);
    EXPECT_EQ(tb->scheduled_ns, 200 * kMs + i * 625 * kMs);
    EXPECT_EQ(tb->scheduled_ns - ta->scheduled_ns, 200 * kMs);
    a.finishTick();
    b.finishTick();
  }
}

TEST(FixedRateScheduler, OverrunSkipsToTheNextTickAndCountsWithoutBacklog) {
  SimulatedClock clock(0);
  StageHealth health;
  FixedRateScheduler scheduler(clock, SchedulerConfig{100 * kMs, 0}, &health);
  // Work durations per tick; 250 ms overruns two grid points (100 and 200), 100 ms exactly ends on
  // the next grid point (not an overrun), 101 ms misses one.
  const std::vector<std::int64_t> work_ms = {10, 250, 10, 100, 101, 10};
  std::vector<std::int64_t> scheduled;
  std::vector<std::uint64_t> skipped;
  for (std::int64_t w : work_ms) {
    auto tick = scheduler.waitNextTick(nullptr);
    ASSERT_TRUE(tick.has_value());
    scheduled.push_back(tick->scheduled_ns / kMs);
    skipped.push_back(tick->skipped_before);
    clock.advanceNs(w * kMs);
    scheduler.finishTick();
  }
  // 0: work to 10 -> next 100. 100: work to 350 -> 200, 300 skipped -> next 400.
  // 400: to 410 -> 500. 500: to 600 -> 600 runs (exactly on time). 600: to 701 -> 700 skipped ->
  // 800.
  EXPECT_EQ(scheduled, (std::vector<std::int64_t>{0, 100, 400, 500, 600, 800}));
  EXPECT_EQ(skipped, (std::vector<std::uint64_t>{0, 0, 2, 0, 0, 1}));
  EXPECT_EQ(scheduler.skipped(), 3u);
  EXPECT_EQ(scheduler.overruns(), 2u);  // the 250 ms and 101 ms ticks ran past their period
  const StageHealthSnapshot s = health.snapshot();
  EXPECT_EQ(s.skipped, 3u);
  EXPECT_EQ(s.overruns, 2u);
  EXPECT_EQ(s.ticks, 6u);
  EXPECT_EQ(s.period_ns, 100 * kMs);
  EXPECT_EQ(s.max_processing_ns, 250 * kMs);
  EXPECT_EQ(s.last_processing_ns, 10 * kMs);
}

TEST(FixedRateScheduler, LateWakeUpSkipsMissedGridPoints) {
  ManualClock clock(0);
  FixedRateScheduler scheduler(clock, SchedulerConfig{100 * kMs, 0});
  auto first = scheduler.waitNextTick(nullptr);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->scheduled_ns, 0);
  scheduler.finishTick();  // next = 100 ms
  std::optional<Tick> late;
  std::thread worker([&] { late = scheduler.waitNextTick(nullptr); });
  while (clock.sleepers() == 0) std::this_thread::yield();
  clock.setNs(350 * kMs);  // the process "was stopped" past 100, 200 and 300
  worker.join();
  ASSERT_TRUE(late.has_value());
  EXPECT_EQ(late->scheduled_ns, 300 * kMs);
  EXPECT_EQ(late->woke_ns, 350 * kMs);
  EXPECT_EQ(late->skipped_before, 2u);  // 100 and 200
  EXPECT_EQ(scheduler.skipped(), 2u);
  EXPECT_EQ(scheduler.overruns(), 0u);  // no tick's work was longer than the period
}

TEST(FixedRateScheduler, StopFlagEndsTheLoop) {
  ManualClock clock(0);
  FixedRateScheduler scheduler(clock, SchedulerConfig{100 * kMs, 0});
  std::atomic<bool> stop{false};
  std::atomic<int> ran{0};
  std::thread worker([&] {
    scheduler.run([&](const Tick&) { ran.fetch_add(1, std::memory_order_relaxed); }, &stop);
  });
  // Drive three ticks by hand: 0 runs at once, then 100 and 200.
  for (int i = 1; i <= 3; ++i) {
    while (ran.load(std::memory_order_relaxed) < i) std::this_thread::yield();
    while (clock.sleepers() == 0) std::this_thread::yield();
    if (i < 3) clock.advanceNs(100 * kMs);
  }
  stop.store(true);
  clock.wakeAll();
  worker.join();
  EXPECT_EQ(ran.load(), 3);
}

TEST(FixedRateScheduler, SimulatedClockRunsFasterThanRealTimeDeterministically) {
  // 1000 ticks of 625 ms = 625 s of simulated time, in well under a second of real time;
  // the number of ticks and their times depend only on the inputs.
  SimulatedClock clock(0);
  FixedRateScheduler scheduler(clock, SchedulerConfig{});
  std::atomic<bool> stop{false};
  std::int64_t last = -1;
  std::uint64_t count = 0;
  scheduler.run(
      [&](const Tick& t) {
        EXPECT_EQ(t.scheduled_ns, static_cast<std::int64_t>(count) * 625 * kMs);
        last = t.scheduled_ns;
        if (++count == 1000) stop.store(true);
      },
      &stop);
  EXPECT_EQ(count, 1000u);
  EXPECT_EQ(last, 999 * 625 * kMs);
  EXPECT_EQ(clock.nowNs(), 999 * 625 * kMs);
}

TEST(SchedulerConfig, MinPeriodMustLieWithinThePeriod) {
  SchedulerConfig c{100 * kMs, 0, Release::kInput, 150 * kMs};
  EXPECT_EQ(c.validate().code(), ErrorCode::kInvalidArgument);
  c.min_period_ns = -1;
  EXPECT_FALSE(c.validate().isOk());
  c.min_period_ns = 100 * kMs;
  EXPECT_TRUE(c.validate().isOk());
}

TEST(FixedRateScheduler, InputReleaseTicksOnInputAtMostOncePerMinPeriodElseIdle) {
  SimulatedClock clock(0);
  StageHealth health;
  WakeSignal wake;
  FixedRateScheduler scheduler(clock, SchedulerConfig{100 * kMs, 0, Release::kInput, 20 * kMs},
                               &health, &wake);
  auto t0 = scheduler.waitNextTick(nullptr);  // the first tick runs at once
  ASSERT_TRUE(t0.has_value());
  EXPECT_EQ(t0->woke_ns, 0);
  clock.advanceNs(5 * kMs);
  wake.notify();  // input during the work, 5 ms after the start: waits for the 20 ms minimum
  scheduler.finishTick();
  auto t1 = scheduler.waitNextTick(nullptr);
  ASSERT_TRUE(t1.has_value());
  EXPECT_TRUE(t1->by_input);
  EXPECT_EQ(t1->woke_ns, 20 * kMs);
  clock.advanceNs(30 * kMs);
  scheduler.finishTick();
  auto t2 = scheduler.waitNextTick(nullptr);  // no input: the idle tick one period after t1
  ASSERT_TRUE(t2.has_value());
  EXPECT_FALSE(t2->by_input);
  EXPECT_EQ(t2->woke_ns, 120 * kMs);
  clock.advanceNs(150 * kMs);  // longer than the period: an overrun
  wake.notify();
  scheduler.finishTick();
  auto t3 = scheduler.waitNextTick(nullptr);  // input arrived during the long work: at once
  ASSERT_TRUE(t3.has_value());
  EXPECT_TRUE(t3->by_input);
  EXPECT_EQ(t3->woke_ns, 270 * kMs);
  scheduler.finishTick();
  EXPECT_EQ(scheduler.overruns(), 1u);
  EXPECT_EQ(scheduler.skipped(), 0u);
  const StageHealthSnapshot s = health.snapshot();
  EXPECT_EQ(s.ticks, 4u);
  EXPECT_EQ(s.overruns, 1u);
  EXPECT_EQ(s.max_processing_ns, 150 * kMs);
}

TEST(FixedRateScheduler, InputFromAnotherThreadReleasesASleepingStage) {
  SteadyClock clock;
  WakeSignal wake;
  // A 10 s period: without the input the second tick would be an idle one, 10 s later.
  FixedRateScheduler scheduler(clock, SchedulerConfig{10'000 * kMs, 0, Release::kInput, 0}, nullptr,
                               &wake);
  ASSERT_TRUE(scheduler.waitNextTick(nullptr).has_value());
  scheduler.finishTick();
  int payload = 0;
  std::thread producer([&] {
    payload = 42;  // published by notify() (release) and read after the wake-up (acquire)
    wake.notify();
  });
  auto t = scheduler.waitNextTick(nullptr);
  producer.join();
  ASSERT_TRUE(t.has_value());
  EXPECT_TRUE(t->by_input);
  EXPECT_EQ(payload, 42);
}

TEST(FixedRateScheduler, StopFlagEndsAnInputWait) {
  SteadyClock clock;
  WakeSignal wake;
  FixedRateScheduler scheduler(clock, SchedulerConfig{10'000 * kMs, 0, Release::kInput, 0}, nullptr,
                               &wake);
  ASSERT_TRUE(scheduler.waitNextTick(nullptr).has_value());
  scheduler.finishTick();
  std::atomic<bool> stop{false};
  std::thread stopper([&] { stop.store(true); });
  EXPECT_FALSE(scheduler.waitNextTick(&stop).has_value());
  stopper.join();
}

}  // namespace
}  // namespace divnav::runtime
