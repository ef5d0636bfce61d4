#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/dataflow/stage_thread.hpp"

namespace divnav::dataflow {
namespace {

struct Count {
  MsgHeader header;
  int value = 0;
};

class Producer final : public Stage {
 public:
  Producer() : Stage("producer") {}
  Status connect(Bus& bus) override {
    auto p = bus.advertise<Count>("count", TopicKind::kStream, name());
    if (!p) return p.status();
    pub_ = *p;
    return Status::ok();
  }
  void tick(const TickContext& ctx) override {
    Loan<Count> l = pub_.loan();
    if (!l) return;
    l->value = static_cast<int>(ctx.index);
    pub_.publish(std::move(l));
  }
  Publisher<Count> pub_;
};

class Consumer final : public Stage {
 public:
  Consumer() : Stage("consumer") {}
  Status connect(Bus& bus) override {
    auto s = bus.subscribe<Count>("count", TopicKind::kStream, Delivery::kQueue);
    if (!s) return s.status();
    sub_ = *s;
    return Status::ok();
  }
  void tick(const TickContext&) override {
    while (auto m = sub_.take()) {
      seen.push_back(m->value);
    }
  }
  void stop() override { stopped = true; }
  Subscription<Count> sub_;
  std::vector<int> seen;
  bool stopped = false;
};

TEST(LockstepExecutor, RunsStagesInOrderOnSimulatedTime) {
  Bus bus;
  Producer p;
  Consumer c;
  ASSERT_TRUE(p.connect(bus).isOk());
  ASSERT_TRUE(c.connect(bus).isOk());
  runtime::SimulatedClock clock(0);
  LockstepExecutor exec(clock, 625'000'000);
  exec.add(p);
  exec.add(c);
  ASSERT_TRUE(exec.start().isOk());
  for (int i = 0; i < 5; ++i) exec.step();
  exec.stop();
  EXPECT_EQ(c.seen, (std::vector<int>{0, 1, 2, 3, 4}));  // same tick: no latency
  EXPECT_EQ(clock.nowNs(), 5 * 625'000'000LL);
  EXPECT_TRUE(c.stopped);
  EXPECT_EQ(c.health().snapshot().ticks, 5u);
}

TEST(StageThread, TwoStagesOnTheirOwnThreadsExchangeEveryMessage) {
  Bus bus;
  Producer p;
  Consumer c;
  ASSERT_TRUE(p.connect(bus).isOk());
  ASSERT_TRUE(c.connect(bus).isOk());
  bus.freeze();
  runtime::SchedulerConfig fast;
  fast.period_ns = 2'000'000;
  p.setSchedule(fast);
  fast.phase_ns = 1'000'000;
  c.setSchedule(fast);
  runtime::SteadyClock clock;
  {
    StageThread tc(c, clock);
    StageThread tp(p, clock);
    while (p.health().snapshot().ticks < 20)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    tp.stopAndJoin();
    // Two more consumer ticks (at least one begun after the producer stopped) drain the rest,
    // however slow the machine.
    const auto ticks_at_stop = c.health().snapshot().ticks;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (c.health().snapshot().ticks < ticks_at_stop + 2 &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    tc.stopAndJoin();
  }
  EXPECT_TRUE(c.stopped);
  ASSERT_FALSE(c.seen.empty());
  for (std::size_t i = 1; i < c.seen.size(); ++i) EXPECT_LT(c.seen[i - 1], c.seen[i]);
  EXPECT_EQ(c.seen.size(), p.health().snapshot().ticks);
}

}  // namespace
}  // namespace divnav::dataflow
