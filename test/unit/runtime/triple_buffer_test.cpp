#include "divnav/runtime/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace divnav::runtime {
namespace {

TEST(TripleBuffer, NothingPublishedMeansNoUpdate) {
  TripleBuffer<int> buffer(7);
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.readBuffer(), 7);
}

TEST(TripleBuffer, ReaderGetsPublishedValueOnce) {
  TripleBuffer<int> buffer(0);
  buffer.writeBuffer() = 42;
  EXPECT_FALSE(buffer.publish());
  ASSERT_TRUE(buffer.update());
  EXPECT_EQ(buffer.readBuffer(), 42);
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.readBuffer(), 42);
}

TEST(TripleBuffer, UnreadValuesAreOverwrittenAndCounted) {
  TripleBuffer<int> buffer(0);
  for (int v = 1; v <= 5; ++v) {
    buffer.writeBuffer() = v;
    EXPECT_EQ(buffer.publish(), v > 1);
  }
  EXPECT_EQ(buffer.overwrittenCount(), 4u);
  ASSERT_TRUE(buffer.update());
  EXPECT_EQ(buffer.readBuffer(), 5);
  buffer.writeBuffer() = 6;
  EXPECT_FALSE(buffer.publish());  // 5 was taken: nothing overwritten
  EXPECT_EQ(buffer.overwrittenCount(), 4u);
  ASSERT_TRUE(buffer.update());
  EXPECT_EQ(buffer.readBuffer(), 6);
}

TEST(TripleBuffer, WriterNeverWritesTheBufferTheReaderHolds) {
  // The reader keeps a value while the writer publishes many more: it must stay intact.
  TripleBuffer<int> buffer(0);
  buffer.writeBuffer() = 1;
  (void)buffer.publish();
  ASSERT_TRUE(buffer.update());
  const int* held = &buffer.readBuffer();
  for (int v = 2; v < 50; ++v) {
    buffer.writeBuffer() = v;
    EXPECT_NE(&buffer.writeBuffer(), held);
    (void)buffer.publish();
  }
  EXPECT_EQ(*held, 1);
  ASSERT_TRUE(buffer.update());
  EXPECT_EQ(buffer.readBuffer(), 49);
}

struct Frame {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 15> payload{};  // payload[k] = seq ^ (k * 0x9e3779b97f4a7c15)
};

bool consistent(const Frame& f) {
  for (std::size_t k = 0; k < f.payload.size(); ++k) {
    if (f.payload[k] != (f.seq ^ (k * 0x9e3779b97f4a7c15ULL))) return false;
  }
  return true;
}

TEST(TripleBuffer, TwoThreadsSeeNoTornOrBackwardValues) {
  constexpr std::uint64_t kPublishes = 200'000;
  TripleBuffer<Frame> buffer;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t seq = 1; seq <= kPublishes; ++seq) {
      Frame& f = buffer.writeBuffer();
      f.seq = seq;
      for (std::size_t k = 0; k < f.payload.size(); ++k) {
        f.payload[k] = seq ^ (k * 0x9e3779b97f4a7c15ULL);
      }
      (void)buffer.publish();
      if (seq % 64 == 0) std::this_thread::yield();
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last_seq = 0;
  std::uint64_t seen = 0;
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    if (buffer.update()) {
      const Frame& f = buffer.readBuffer();
      if (!consistent(f)) ++torn;
      if (f.seq <= last_seq) ++backwards;
      last_seq = f.seq;
      ++seen;
    } else if (finished) {
      break;
    } else {
      std::this_thread::yield();
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last_seq, kPublishes);  // the final value always arrives
  EXPECT_GE(seen, 1u);
  // Every publish is either seen by the reader or counted as overwritten by the writer.
  EXPECT_EQ(seen + buffer.overwrittenCount(), kPublishes);
}

TEST(TripleBuffer, PreSizedBuffersAreReused) {
  TripleBuffer<std::vector<float>> buffer(std::vector<float>(1024, 0.0f));
  const float* storage = buffer.writeBuffer().data();
  std::vector<const float*> seen{storage};
  for (int i = 0; i < 10; ++i) {
    auto& v = buffer.writeBuffer();
    ASSERT_EQ(v.size(), 1024u);
    v.assign(v.size(), static_cast<float>(i));  // same size: no reallocation
    (void)buffer.publish();
    if (i % 3 == 0) (void)buffer.update();
    seen.push_back(buffer.writeBuffer().data());
  }
  // Only the three original allocations ever appear.
  std::vector<const float*> distinct;
  for (const float* p : seen) {
    bool known = false;
    for (const float* q : distinct) known = known || (p == q);
    if (!known) distinct.push_back(p);
  }
  EXPECT_LE(distinct.size(), 3u);
}

}  // namespace
}  // namespace divnav::runtime
