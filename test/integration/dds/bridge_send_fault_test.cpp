// The bridge's send side: its test-only send fault shim (BridgeOptions::test_send_fault), as
// `divnav faults` uses it, and its send threads (one per topic or one per process): a bus topic
// bridged to DDS, read back by a plain DDS reader with the bridge's QoS.
#include <gtest/gtest.h>

#include <vector>

#include "dds_test_support.hpp"
#include "divnav/bridge/bridge.hpp"
#include "divnav/dataflow/action_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/reader.hpp"

namespace divnav::bridge {
namespace {

using dataflow::ActionMsg;
using dataflow::Bus;
namespace topics = dataflow::topics;

/// Publishes action ids 1..n on the bus with `fault` on the action topic; returns the ids in the
/// order a DDS reader got them (up to 10 s).
std::vector<std::uint64_t> sendThrough(const BridgeOptions::SendFault& fault, int n,
                                       bool send_thread_per_topic = true) {
  auto domain = dds::testing::joinTestDomain();
  EXPECT_TRUE(domain) << domain.status().toString();
  if (!domain) return {};
  const dds::Participant& p = domain->participant;
  auto topic = dds::Topic<divnav_msg_Action>::create(p, "divnav/action");
  EXPECT_TRUE(topic);
  const BridgeOptions plain;
  auto reader = dds::Reader<divnav_msg_Action>::create(
      p, *topic, qosFor(dataflow::TopicKind::kEvent, plain).get());
  EXPECT_TRUE(reader);

  Bus bus;
  auto pub = bus.advertise<ActionMsg>(topics::kAction.name, topics::kAction.kind, "test");
  EXPECT_TRUE(pub.status().isOk());
  BridgeOptions options;
  options.test_send_fault = fault;
  options.send_thread_per_topic = send_thread_per_topic;
  auto bridges = BridgeSet::attach(bus, p, options, nullptr);
  EXPECT_TRUE(bridges) << bridges.status().toString();
  if (!bridges || !reader || !pub) return {};
  bus.freeze();
  EXPECT_TRUE((*bridges)->start().isOk());
  EXPECT_TRUE(
      dds::testing::waitFor([&] { return (*bridges)->find("action")->matched() > 0; }, 10000));
  for (int i = 1; i <= n; ++i) {
    auto m = pub->loan();
    EXPECT_TRUE(static_cast<bool>(m));
    if (!m) break;
    m->action_id = static_cast<std::uint64_t>(i);
    m->header.source_seq = static_cast<std::uint64_t>(i);
    pub->publish(std::move(m));
  }
  std::vector<std::uint64_t> got;
  dds::Sample<divnav_msg_Action> s;
  dds_sample_info_t info{};
  (void)dds::testing::waitFor(
      [&] {
        while (true) {
          auto r = reader->takeNext(s, info);
          if (!r || !*r) break;
          if (info.valid_data) got.push_back(s->action_id);
        }
        return got.size() >= static_cast<std::size_t>(n);
      },
      10000);
  (*bridges)->stop(200);
  return got;
}

TEST(BridgeSendFault, ReorderWritesEveryNthMessageAfterTheNextOne) {
  BridgeOptions::SendFault f;
  f.topic = "action";
  f.reorder_every = 2;
  // 2 behind 3, 4 behind 5; 6 has no next message and goes alone once it waited 1 s.
  EXPECT_EQ(sendThrough(f, 6), (std::vector<std::uint64_t>{1, 3, 2, 5, 4, 6}));
}

TEST(BridgeSendFault, DelayKeepsEveryMessageAndItsOrder) {
  BridgeOptions::SendFault f;
  f.topic = "action";
  f.delay_ms = 150;
  EXPECT_EQ(sendThrough(f, 5), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
}

TEST(BridgeSendFault, DelayKeepsTheOrderOnOneSendThreadPerProcessToo) {
  BridgeOptions::SendFault f;
  f.topic = "action";
  f.delay_ms = 150;
  EXPECT_EQ(sendThrough(f, 5, false), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(sendThrough({}, 5, false), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
}

/// Send threads BridgeSet::start() runs for a bus that writes action and pose (`write`) or
/// only reads pose.
std::size_t sendThreadsFor(bool per_topic, bool write) {
  auto domain = dds::testing::joinTestDomain();
  EXPECT_TRUE(domain) << domain.status().toString();
  if (!domain) return 0;
  Bus bus;
  auto action = bus.advertise<ActionMsg>(topics::kAction.name, topics::kAction.kind, "test");
  EXPECT_TRUE(action.status().isOk());
  dataflow::Publisher<dataflow::PoseMsg> pose_pub;
  dataflow::Subscription<dataflow::PoseMsg> pose_sub;
  EXPECT_TRUE((write ? bus.advertise(pose_pub, topics::kPose, "test")
                     : bus.subscribe(pose_sub, topics::kPose, dataflow::Delivery::kLatest))
                  .isOk());
  BridgeOptions options;
  options.send_thread_per_topic = per_topic;
  auto bridges = BridgeSet::attach(bus, domain->participant, options, nullptr);
  EXPECT_TRUE(bridges) << bridges.status().toString();
  if (!bridges) return 0;
  bus.freeze();
  EXPECT_TRUE((*bridges)->start().isOk());
  const std::size_t n = (*bridges)->sendThreads();
  (*bridges)->stop(0);
  EXPECT_EQ((*bridges)->sendThreads(), 0U);
  return n;
}

TEST(BridgeSendThreads, OnePerWrittenTopicOrOneForTheProcess) {
  EXPECT_EQ(sendThreadsFor(true, true), 2U);   // action, pose
  EXPECT_EQ(sendThreadsFor(false, true), 1U);  // both on one
  EXPECT_EQ(sendThreadsFor(true, false), 1U);  // action; pose is read
}

TEST(BridgeSendFault, AnotherTopicsFaultLeavesThisOneAlone) {
  BridgeOptions::SendFault f;
  f.topic = "candidates";
  f.reorder_every = 2;
  EXPECT_EQ(sendThrough(f, 4), (std::vector<std::uint64_t>{1, 2, 3, 4}));
}

}  // namespace
}  // namespace divnav::bridge
