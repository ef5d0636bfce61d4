// InputSlot: DDS listener -> triple buffer -> worker, with dropped/rejected accounting.
#include "divnav/dds/input_slot.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>
#include <thread>

#include "dds_test_support.hpp"
#include "divnav/dds/conversions.hpp"
#include "divnav/dds/health_publisher.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/runtime/fixed_rate_scheduler.hpp"

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::testTopicName;
using testing::waitFor;

Status rejectZeroTicks(const divnav_msg_StageHealth& s) {
  if (s.ticks == 0) return Status(ErrorCode::kInvalidArgument, "ticks 0");
  return Status::ok();
}

Sample<divnav_msg_StageHealth> sample(std::uint64_t ticks) {
  Sample<divnav_msg_StageHealth> msg;
  std::snprintf(msg->stage, sizeof(msg->stage), "integrate");
  msg->ticks = ticks;
  return msg;
}

TEST(InputSlot, WorkerGetsTheNewestSampleAndOverwrittenOnesAreCountedDropped) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto topic = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("in"));
  ASSERT_TRUE(topic);
  runtime::StageHealth health;
  auto slot = InputSlot<divnav_msg_StageHealth>::create(
      domain->participant, *topic, streamQos().get(), &health, &rejectZeroTicks);
  ASSERT_TRUE(slot) << slot.status().toString();
  auto writer =
      Writer<divnav_msg_StageHealth>::create(domain->participant, *topic, streamQos().get());
  ASSERT_TRUE(writer);
  EXPECT_EQ((*slot)->takeLatest(), nullptr);
  EXPECT_EQ((*slot)->current(), nullptr);
  for (std::uint64_t t = 1; t <= 5; ++t) ASSERT_TRUE(writer->write(sample(t).get()));
  ASSERT_TRUE(waitFor([&] { return (*slot)->accepted() == 5; }, 5000));
  const divnav_msg_StageHealth* latest = (*slot)->takeLatest();
  ASSERT_NE(latest, nullptr);
  EXPECT_EQ(latest->ticks, 5u);
  EXPECT_STREQ(latest->stage, "integrate");
  EXPECT_EQ((*slot)->takeLatest(), nullptr);  // nothing new
  ASSERT_NE((*slot)->current(), nullptr);
  EXPECT_EQ((*slot)->current()->ticks, 5u);
  EXPECT_EQ(health.snapshot().dropped, 4u);
  EXPECT_EQ(health.snapshot().rejected, 0u);
  // A rejected sample is counted and never reaches the worker.
  ASSERT_TRUE(writer->write(sample(0).get()));
  ASSERT_TRUE(waitFor([&] { return health.snapshot().rejected == 1; }, 5000));
  EXPECT_EQ((*slot)->takeLatest(), nullptr);
  ASSERT_TRUE(writer->write(sample(6).get()));
  ASSERT_TRUE(waitFor([&] { return (*slot)->accepted() == 6; }, 5000));
  latest = (*slot)->takeLatest();
  ASSERT_NE(latest, nullptr);
  EXPECT_EQ(latest->ticks, 6u);
  EXPECT_EQ((*slot)->concurrentCallbacks(), 0u);
}

TEST(InputSlot, ConcurrentWriterAndWorkerNeverSeeOlderOrTornSamples) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto topic = Topic<divnav_msg_PatchEmbeddings>::create(domain->participant, testTopicName("in"));
  ASSERT_TRUE(topic);
  runtime::StageHealth health;
  auto slot = InputSlot<divnav_msg_PatchEmbeddings>::create(domain->participant, *topic,
                                                            streamQos().get(), &health);
  ASSERT_TRUE(slot) << slot.status().toString();
  auto writer =
      Writer<divnav_msg_PatchEmbeddings>::create(domain->participant, *topic, streamQos().get());
  ASSERT_TRUE(writer);
  constexpr std::uint64_t kSamples = 2000;
  std::thread producer([&] {
    std::vector<float> data(1024);
    for (std::uint64_t seq = 1; seq <= kSamples; ++seq) {
      std::fill(data.begin(), data.end(), static_cast<float>(seq));
      Sample<divnav_msg_PatchEmbeddings> msg;
      msg->header.seq = seq;
      msg->grid_rows = 1;
      msg->grid_cols = 1;
      msg->dim = static_cast<std::uint32_t>(data.size());
      lend(msg->data, data.data(), data.size());
      ASSERT_TRUE(writer->write(msg.get()));
    }
  });
  std::uint64_t last = 0, seen = 0, torn = 0, backwards = 0;
  while (last < kSamples) {
    const auto* s = (*slot)->takeLatest();
    if (s == nullptr) {
      std::this_thread::yield();
      continue;
    }
    ++seen;
    if (s->header.seq <= last) ++backwards;
    last = s->header.seq;
    for (std::uint32_t i = 0; i < s->data._length; ++i) {
      if (s->data._buffer[i] != static_cast<float>(s->header.seq)) {
        ++torn;
        break;
      }
    }
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kSamples);
  EXPECT_EQ((*slot)->accepted(),
            kSamples);  // same-process writer: every write reaches the listener
  EXPECT_EQ(seen + health.snapshot().dropped, kSamples);
  EXPECT_EQ((*slot)->concurrentCallbacks(), 0u);
}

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
