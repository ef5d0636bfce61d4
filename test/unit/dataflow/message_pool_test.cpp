#include "divnav/dataflow/message_pool.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace divnav::dataflow {
namespace {

struct Payload {
  std::vector<float> values;
};

TEST(MessagePool, RecyclesReleasedSlotsAndKeepsTheirCapacity) {
  MessagePool<Payload> pool(4);
  PoolSlot<Payload>* a = pool.acquire();
  ASSERT_NE(a, nullptr);
  a->value.values.resize(1000);
  const float* storage = a->value.values.data();
  { MessageRef<Payload> ref(a); }  // releases the only reference
  PoolSlot<Payload>* b = pool.acquire();
  EXPECT_EQ(b, a);
  EXPECT_EQ(pool.slotCount(), 1u);
  b->value.values.clear();
  b->value.values.resize(1000);
  EXPECT_EQ(b->value.values.data(), storage);  // no new allocation
  MessageRef<Payload> keep(b);
}

TEST(MessagePool, GrowsToItsLimitThenRefuses) {
  MessagePool<Payload> pool(3);
  std::vector<MessageRef<Payload>> held;
  for (int i = 0; i < 3; ++i) {
    PoolSlot<Payload>* s = pool.acquire();
    ASSERT_NE(s, nullptr);
    held.emplace_back(s);
  }
  EXPECT_EQ(pool.acquire(), nullptr);
  held.pop_back();
  PoolSlot<Payload>* again = pool.acquire();
  EXPECT_NE(again, nullptr);
  held.emplace_back(again);  // adopt the reference (an unreleased slot outlives the pool: a leak)
}

TEST(MessagePool, AReferenceMayOutliveItsPool) {
  MessageRef<Payload> survivor;
  {
    MessagePool<Payload> pool(4);
    PoolSlot<Payload>* a = pool.acquire();
    ASSERT_NE(a, nullptr);
    a->value.values.assign(10, 1.5f);
    survivor = MessageRef<Payload>(a);
    MessageRef<Payload> released(pool.acquire());  // a free slot: freed with the pool
  }
  ASSERT_TRUE(survivor);
  EXPECT_EQ(survivor->values.size(), 10u);  // still valid (ASan would flag a use after free)
  survivor.reset();                         // the last reference frees the orphaned slot
}

}  // namespace
}  // namespace divnav::dataflow
