#include "divnav/graph/query_inbox.hpp"

#include <gtest/gtest.h>

#include "divnav/dataflow/bus.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

struct Inbox {
  Bus bus;
  Publisher<QuerySetMsg> out;
  Subscription<QuerySetMsg> in;
  QueryInbox inbox;
  Inbox() {
    EXPECT_TRUE(bus.advertise(out, topics::kQuerySet, "test").isOk());
    EXPECT_TRUE(bus.subscribe(in, topics::kQuerySet, Delivery::kQueue).isOk());
  }
  void send(std::uint64_t id) {
    Loan<QuerySetMsg> l = out.loan();
    ASSERT_TRUE(l);
    l->query_id = id;
    out.publish(std::move(l));
  }
};

TEST(QueryInbox, AFrameGetsTheNewestQueryAtMostItsEpoch) {
  Inbox t;
  t.send(1);
  t.send(2);
  t.send(3);
  t.inbox.collect(t.in);
  EXPECT_FALSE(t.inbox.waitingFor(3));
  EXPECT_TRUE(t.inbox.waitingFor(4));
  // A frame of query 2: query 3 arrived early but is held back for the frames of its epoch.
  const QuerySetMsg* q = t.inbox.next(2, true);
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(q->query_id, 2u);
  EXPECT_EQ(t.inbox.next(2, true), nullptr);  // nothing new for the next frame of query 2
  q = t.inbox.next(3, true);
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(q->query_id, 3u);
  EXPECT_EQ(t.inbox.appliedId(), 3u);
  t.send(2);  // an old set again: ignored
  t.inbox.collect(t.in);
  EXPECT_EQ(t.inbox.next(9, true), nullptr);
}

TEST(QueryInbox, OnATimerOrForAFrameOfUnknownEpochTheNewestApplies) {
  Inbox t;
  t.send(4);
  t.send(5);
  t.inbox.collect(t.in);
  const QuerySetMsg* q = t.inbox.next(0, true);  // epoch 0: a camera that knows no query
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(q->query_id, 5u);
  t.send(6);
  t.inbox.collect(t.in);
  q = t.inbox.next(1, false);  // timer: at once, whatever the frame
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(q->query_id, 6u);
}

}  // namespace
}  // namespace divnav::graph
