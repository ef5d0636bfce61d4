// Status conditions the stages rely on to notice stalled or dead peers: deadline missed,
// incompatible QoS, liveliness.
#include <gtest/gtest.h>

#include "dds_test_support.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/waitset.hpp"
#include "divnav/dds/writer.hpp"

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::testTopicName;
using testing::waitFor;

Sample<divnav_msg_StageHealth> healthSample(std::uint64_t ticks) {
  Sample<divnav_msg_StageHealth> msg;
  std::snprintf(msg->stage, sizeof(msg->stage), "query");
  msg->ticks = ticks;
  return msg;
}

TEST(Status, RequestedAndOfferedDeadlineMissedFireWhenTheWriterGoesSilent) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  QosBuilder qos;
  qos.reliable().keepLast(1).deadline(250);
  auto topic = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("hb"));
  ASSERT_TRUE(topic);
  auto writer = Writer<divnav_msg_StageHealth>::create(domain->participant, *topic, qos.get());
  auto reader = Reader<divnav_msg_StageHealth>::create(domain->participant, *topic, qos.get());
  ASSERT_TRUE(writer && reader);
  ASSERT_TRUE(reader->setStatusMask(DDS_REQUESTED_DEADLINE_MISSED_STATUS));
  auto ws = WaitSet::create(domain->participant);
  ASSERT_TRUE(ws);
  ASSERT_TRUE(ws->attach(*reader, 5));
  // Writing every 10 ms keeps the 250 ms deadline (25x margin against scheduler stalls).
  for (std::uint64_t t = 1; t <= 20; ++t) {
    ASSERT_TRUE(writer->write(healthSample(t).get()));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  auto before = reader->requestedDeadlineMissed();
  ASSERT_TRUE(before);
  EXPECT_EQ(before->total_count, 0u);
  // Silence: the status condition triggers within a few deadlines.
  dds_attach_t token[1] = {0};
  auto n = ws->wait(token, 2'000'000'000LL);
  ASSERT_TRUE(n);
  ASSERT_EQ(*n, 1u);
  EXPECT_EQ(token[0], 5);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  auto after = reader->requestedDeadlineMissed();
  ASSERT_TRUE(after);
  EXPECT_GE(after->total_count, 2u) << "one miss per period of silence";
  auto offered = writer->offeredDeadlineMissed();
  ASSERT_TRUE(offered);
  EXPECT_GE(offered->total_count, 2u);
}

TEST(Status, ReaderDeadlineShorterThanWritersIsIncompatibleAndDoesNotMatch) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto topic = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("hb"));
  ASSERT_TRUE(topic);
  QosBuilder writer_qos;
  writer_qos.reliable().deadline(700);
  QosBuilder reader_qos;
  reader_qos.reliable().deadline(100);
  auto writer =
      Writer<divnav_msg_StageHealth>::create(domain->participant, *topic, writer_qos.get());
  auto reader =
      Reader<divnav_msg_StageHealth>::create(domain->participant, *topic, reader_qos.get());
  ASSERT_TRUE(writer && reader);
  ASSERT_TRUE(waitFor(
      [&] {
        auto s = reader->requestedIncompatibleQos();
        return s && s->total_count >= 1;
      },
      5000));
  auto s = reader->requestedIncompatibleQos();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->last_policy_id, DDS_DEADLINE_QOS_POLICY_ID);
  auto matched = reader->subscriptionMatched();
  ASSERT_TRUE(matched);
  EXPECT_EQ(matched->current_count, 0u);
}

TEST(Status, LivelinessShowsTheWriterAliveThenGone) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  QosBuilder qos;
  qos.reliable().livelinessAutomatic(300);
  auto topic = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("hb"));
  ASSERT_TRUE(topic);
  auto reader = Reader<divnav_msg_StageHealth>::create(domain->participant, *topic, qos.get());
  auto writer = Writer<divnav_msg_StageHealth>::create(domain->participant, *topic, qos.get());
  ASSERT_TRUE(writer && reader);
  ASSERT_TRUE(writer->write(healthSample(1).get()));
  ASSERT_TRUE(waitFor(
      [&] {
        auto s = reader->livelinessChanged();
        return s && s->alive_count == 1;
      },
      5000));
  writer->reset();
  ASSERT_TRUE(waitFor(
      [&] {
        auto s = reader->livelinessChanged();
        return s && s->alive_count == 0;
      },
      5000));
}

}  // namespace
}  // namespace divnav::dds
