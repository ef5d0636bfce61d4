#include "divnav/dataflow/topic.hpp"

#include <gtest/gtest.h>

#include "divnav/dataflow/bus.hpp"

namespace divnav::dataflow {
namespace {

struct Msg {
  MsgHeader header;
  std::vector<int> data;
};

TEST(Bus, EveryReaderGetsTheSameBufferByPointer) {
  Bus bus;
  auto pub = bus.advertise<Msg>("t", TopicKind::kStream, "test");
  ASSERT_TRUE(pub.hasValue());
  auto a = bus.subscribe<Msg>("t", TopicKind::kStream, Delivery::kQueue);
  auto b = bus.subscribe<Msg>("t", TopicKind::kStream, Delivery::kLatest);
  ASSERT_TRUE(a.hasValue());
  ASSERT_TRUE(b.hasValue());
  Loan<Msg> loan = pub->loan();
  ASSERT_TRUE(loan);
  loan->data = {1, 2, 3};
  EXPECT_EQ(pub->publish(std::move(loan)), 0);
  MessageRef<Msg> ra = a->take();
  MessageRef<Msg> rb = b->take();
  ASSERT_TRUE(ra);
  ASSERT_TRUE(rb);
  EXPECT_EQ(ra.get(), rb.get());  // no copy
  EXPECT_EQ(ra->header.seq, 1u);
  EXPECT_GT(ra->header.publish_ns, 0);
}

TEST(Bus, ASubscriptionMadeWithASubscriberWakeNotifiesItOnEveryDelivery) {
  Bus bus;
  auto pub = bus.advertise<Msg>("t", TopicKind::kStream, "test");
  runtime::WakeSignal wake;
  bus.setSubscriber(&wake, nullptr);
  auto woken = bus.subscribe<Msg>("t", TopicKind::kStream, Delivery::kQueue);
  bus.setSubscriber(nullptr, nullptr);
  auto quiet = bus.subscribe<Msg>("t", TopicKind::kStream, Delivery::kLatest);
  ASSERT_TRUE(pub.hasValue() && woken.hasValue() && quiet.hasValue());
  const std::uint32_t before = wake.current();
  for (int i = 0; i < 3; ++i) {
    Loan<Msg> l = pub->loan();
    ASSERT_TRUE(l);
    pub->publish(std::move(l));
  }
  EXPECT_EQ(wake.current(), before + 3);  // the second subscription has no signal
  EXPECT_TRUE(woken->take());
  EXPECT_TRUE(quiet->take());
}

TEST(Bus, OneProducerPerTopicAndOneTypePerName) {
  Bus bus;
  ASSERT_TRUE(bus.advertise<Msg>("t", TopicKind::kStream, "first").hasValue());
  auto second = bus.advertise<Msg>("t", TopicKind::kStream, "second");
  EXPECT_EQ(second.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(second.status().message().find("first"), std::string::npos);
  struct Other {
    MsgHeader header;
  };
  EXPECT_FALSE(bus.subscribe<Other>("t", TopicKind::kStream, Delivery::kQueue).hasValue());
  EXPECT_FALSE(bus.subscribe<Msg>("t", TopicKind::kState, Delivery::kQueue).hasValue());
  bus.freeze();
  EXPECT_FALSE(bus.subscribe<Msg>("t", TopicKind::kStream, Delivery::kQueue).hasValue());
}

TEST(Bus, TheProducersPoolSizeWinsWhoeverCreatedTheTopic) {
  Bus bus;
  ASSERT_TRUE(bus.subscribe<Msg>("t", TopicKind::kKeyedState, Delivery::kQueue).hasValue());
  auto pub = bus.advertise<Msg>("t", TopicKind::kKeyedState, "test", /*max_slots=*/500);
  ASSERT_TRUE(pub.hasValue());
  std::vector<Loan<Msg>> held;
  for (int i = 0; i < 500; ++i) held.push_back(pub->loan());
  for (const auto& l : held) EXPECT_TRUE(l);
  EXPECT_FALSE(pub->loan());
}

TEST(Bus, AReaderHoldingEveryBufferMakesThePublisherDropNotBlock) {
  Bus bus;
  auto pub = bus.advertise<Msg>("t", TopicKind::kStream, "test", /*max_slots=*/2);
  auto sub = bus.subscribe<Msg>("t", TopicKind::kStream, Delivery::kQueue);
  ASSERT_TRUE(pub.hasValue());
  ASSERT_TRUE(pub->publish(pub->loan()) == 0);
  ASSERT_TRUE(pub->publish(pub->loan()) == 0);
  EXPECT_FALSE(pub->loan());  // both slots still queued
  LocalTopic<Msg>* topic = bus.topic<Msg>("t");
  ASSERT_NE(topic, nullptr);
  EXPECT_EQ(topic->dropped(), 1u);
  MessageRef<Msg> first = sub->take();
  first.reset();
  EXPECT_TRUE(pub->loan());
}

}  // namespace
}  // namespace divnav::dataflow
