#include "divnav/dataflow/mailbox.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>

namespace divnav::dataflow {
namespace {

struct Msg {
  int value = 0;
};

PoolSlot<Msg>* make(MessagePool<Msg>& pool, int v) {
  PoolSlot<Msg>* s = pool.acquire();
  if (s == nullptr) throw std::runtime_error("pool exhausted");
  s->value.value = v;
  return s;
}

TEST(Mailbox, LatestKeepsOnlyTheNewestAndCountsTheRest) {
  MessagePool<Msg> pool(8);
  Mailbox<Msg> box(Delivery::kLatest);
  for (int v = 1; v <= 3; ++v) {
    PoolSlot<Msg>* s = make(pool, v);
    const bool kept = box.deliver(s);
    EXPECT_EQ(kept, v == 1);
    MessageRef<Msg> producer_ref(s);  // the producer lets go of its own reference
  }
  EXPECT_EQ(box.dropped(), 2u);
  MessageRef<Msg> got = box.take();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->value, 3);
  EXPECT_FALSE(box.take());
  got.reset();
  // The replaced message's slot was recycled for the third one: two slots in all.
  EXPECT_EQ(pool.slotCount(), 2u);
  std::vector<MessageRef<Msg>> again;
  for (int i = 0; i < 2; ++i) again.emplace_back(pool.acquire());
  EXPECT_EQ(pool.slotCount(), 2u);  // both free again: recycled, not grown
}

TEST(Mailbox, QueueKeepsOrder) {
  MessagePool<Msg> pool(8);
  Mailbox<Msg> box(Delivery::kQueue);
  for (int v = 1; v <= 5; ++v) {
    PoolSlot<Msg>* s = make(pool, v);
    EXPECT_TRUE(box.deliver(s));
    MessageRef<Msg> producer_ref(s);
  }
  for (int v = 1; v <= 5; ++v) {
    MessageRef<Msg> got = box.take();
    ASSERT_TRUE(got);
    EXPECT_EQ(got->value, v);
  }
  EXPECT_FALSE(box.take());
  EXPECT_EQ(box.dropped(), 0u);
}

TEST(Mailbox, ProducerAndConsumerThreadsLoseNothingInQueueMode) {
  MessagePool<Msg> pool(256);
  Mailbox<Msg> box(Delivery::kQueue);
  constexpr int kCount = 20000;
  long long sum = 0;
  int received = 0;
  std::thread consumer([&] {
    int expected = 1;
    while (received < kCount) {
      if (MessageRef<Msg> m = box.take()) {
        EXPECT_EQ(m->value, expected);
        ++expected;
        sum += m->value;
        ++received;
      } else {
        std::this_thread::yield();  // the producer delivers every value eventually
      }
    }
  });
  for (int v = 1; v <= kCount;) {
    PoolSlot<Msg>* s = pool.acquire();
    if (s == nullptr) {
      std::this_thread::yield();  // every slot in flight: wait for the consumer
      continue;
    }
    s->value.value = v;
    if (!box.deliver(s)) {
      MessageRef<Msg> r(s);
      std::this_thread::yield();
      continue;  // ring full: retry the same value (the test wants every one)
    }
    MessageRef<Msg> r(s);
    ++v;
  }
  consumer.join();
  EXPECT_EQ(received, kCount);
  EXPECT_EQ(sum, static_cast<long long>(kCount) * (kCount + 1) / 2);
}

}  // namespace
}  // namespace divnav::dataflow
