// StageHealth: the sample made from the runtime counters, and the keyed, durable publisher a
// monitor that starts late still reads (one sample per stage, the latest).
#include "divnav/dds/health_publisher.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>

#include "dds_test_support.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/runtime/fixed_rate_scheduler.hpp"

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::waitFor;

TEST(HealthMessage, CarriesTheRuntimeCounters) {
  runtime::StageHealth health;
  health.setPeriodNs(625'000'000);
  health.recordTick(1234);
  health.addOverruns(2);
  health.addDropped(3);
  health.addRejected(4);
  health.setLastSourceSeq(99);
  divnav_msg_StageHealth msg{};
  toHealthMessage(health.snapshot(),
                  "a-stage-name-longer-than-the-sixty-four-character-bound-of-the-idl-xx",
                  divnav_msg_STAGE_RUNNING, 555, msg);
  EXPECT_EQ(std::string(msg.stage).size(), 64u);
  EXPECT_EQ(msg.state, divnav_msg_STAGE_RUNNING);
  EXPECT_EQ(msg.stamp_ns, 555);
  EXPECT_EQ(msg.period_ns, 625'000'000);
  EXPECT_EQ(msg.ticks, 1u);
  EXPECT_EQ(msg.last_processing_ns, 1234);
  EXPECT_EQ(msg.overruns, 2u);
  EXPECT_EQ(msg.dropped, 3u);
  EXPECT_EQ(msg.rejected, 4u);
  EXPECT_EQ(msg.last_source_seq, 99u);
}

TEST(HealthPublisher, OneKeyedSamplePerStageWithTheLatestCounters) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  runtime::SimulatedClock clock(0);
  auto bad = HealthPublisher::create(domain->participant, "", clock);
  EXPECT_FALSE(bad);
  auto integrate = HealthPublisher::create(domain->participant, "integrate", clock);
  auto update = HealthPublisher::create(domain->participant, "update", clock);
  ASSERT_TRUE(integrate && update) << integrate.status().toString();
  // Drive a scheduler for 4 ticks of simulated time; publish health at each tick.
  runtime::StageHealth health;
  runtime::FixedRateScheduler scheduler(clock, runtime::SchedulerConfig{}, &health);
  std::atomic<bool> stop{false};
  scheduler.run(
      [&](const runtime::Tick& tick) {
        clock.advanceNs(1'000'000);  // 1 ms of "work"
        ASSERT_TRUE(integrate->publish(health.snapshot(), divnav_msg_STAGE_RUNNING));
        if (tick.index == 3) stop.store(true);
      },
      &stop);
  ASSERT_TRUE(update->publish(runtime::StageHealthSnapshot{}, divnav_msg_STAGE_STARTING));
  // A monitor that starts now gets exactly one (the latest) sample per stage.
  auto topic =
      Topic<divnav_msg_StageHealth>::create(domain->participant, topic_names::kStageHealth);
  ASSERT_TRUE(topic);
  auto monitor =
      Reader<divnav_msg_StageHealth>::create(domain->participant, *topic, healthQos().get());
  ASSERT_TRUE(monitor);
  std::map<std::string, divnav_msg_StageHealth> latest;
  std::size_t count = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        auto loan = monitor->takeLoaned();
        if (loan) {
          for (std::size_t i = 0; i < loan->size(); ++i) {
            if (!loan->validData(i)) continue;
            latest[(*loan)[i].stage] = (*loan)[i];
            ++count;
          }
        }
        return latest.size() == 2;
      },
      5000));
  EXPECT_EQ(count, 2u);
  EXPECT_EQ(latest["integrate"].state, divnav_msg_STAGE_RUNNING);
  EXPECT_EQ(latest["integrate"].ticks, 3u);  // published before the 4th tick was recorded
  EXPECT_EQ(latest["integrate"].period_ns, 625'000'000);
  EXPECT_EQ(latest["integrate"].last_processing_ns, 1'000'000);
  EXPECT_EQ(latest["integrate"].stamp_ns, 3 * 625'000'000LL + 1'000'000);
  EXPECT_EQ(latest["update"].state, divnav_msg_STAGE_STARTING);
}

}  // namespace
}  // namespace divnav::dds
