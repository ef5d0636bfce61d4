// The integrate stage's pairing of an observation with the patch embeddings of the same frame,
// whatever order the halves arrive in: the order the wire-reorder fault scenario produces (frame
// k+1 before frame k, each half on its own DDS topic), a lagging encoder, a half whose partner
// never comes.
#include "divnav/graph/integrate_stage.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core_graph_fixture.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;
using testing::must;

struct PairingRig {
  PairingRig() : stage("integrate", IntegrateStageConfig{testing::smallMap(), {}}), exec(clock, 1) {
    EXPECT_TRUE(stage.connect(bus).isOk());
    obs = *bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                         "test");
    patches = *bus.advertise<PatchEmbeddingsMsg>(topics::kPatchEmbeddings.name,
                                                 topics::kPatchEmbeddings.kind, "test");
    out = *bus.subscribe<CellMeasurementsMsg>(topics::kCellMeasurements.name,
                                              topics::kCellMeasurements.kind, Delivery::kQueue);
    bus.freeze();
    exec.add(stage);
    EXPECT_TRUE(exec.start().isOk());
  }
  ~PairingRig() { exec.stop(); }

  /// Frame `seq` of the walking camera (frame index seq - 1, as the graph tests number them).
  /// `frame_index` (default seq - 1) chooses the camera pose; the stamp is frame_index + 1
  /// periods, so a source that numbers from 1 again still stamps later.
  void observation(std::uint64_t seq, int frame_index = -1) {
    const int k = indexOf(seq, frame_index);
    Loan<ObservationMsg> o = obs.loan();
    testing::fillObservation(testing::frame(k), seq, must(o));
    o->header.source_stamp_ns = stampNs(k);
    obs.publish(std::move(o));
  }
  void embeddings(std::uint64_t seq, int frame_index = -1) {
    const int k = indexOf(seq, frame_index);
    Loan<PatchEmbeddingsMsg> p = patches.loan();
    testing::fillPatches(testing::frame(k), seq, must(p));
    p->header.source_stamp_ns = stampNs(k);
    patches.publish(std::move(p));
  }
  static int indexOf(std::uint64_t seq, int frame_index) {
    return frame_index >= 0 ? frame_index : static_cast<int>(seq) - 1;
  }
  static std::int64_t stampNs(int k) { return static_cast<std::int64_t>(k + 1) * 625'000'000; }
  void frame(std::uint64_t seq, int frame_index = -1) {
    observation(seq, frame_index);
    embeddings(seq, frame_index);
  }
  /// One tick; the source_seq of every frame it published, in order.
  std::vector<std::uint64_t> tick() {
    exec.step();
    std::vector<std::uint64_t> seqs;
    while (auto m = out.take()) seqs.push_back(m->header.source_seq);
    integrated.insert(integrated.end(), seqs.begin(), seqs.end());
    return seqs;
  }
  std::uint64_t lost() const { return stage.health().snapshot().lost; }
  std::uint64_t dropped() const { return stage.health().snapshot().dropped; }

  runtime::SimulatedClock clock{0};
  Bus bus;
  IntegrateStage stage;
  LockstepExecutor exec;
  Publisher<ObservationMsg> obs;
  Publisher<PatchEmbeddingsMsg> patches;
  Subscription<CellMeasurementsMsg> out;
  std::vector<std::uint64_t> integrated;
};

using Seqs = std::vector<std::uint64_t>;

TEST(IntegratePairing, FramesInOrderArePairedOneATick) {
  PairingRig r;
  for (std::uint64_t s = 1; s <= 5; ++s) {
    r.frame(s);
    EXPECT_EQ(r.tick(), Seqs{s});
  }
  EXPECT_EQ(r.lost(), 0u);
  EXPECT_EQ(r.dropped(), 0u);
}

TEST(IntegratePairing, TwoFramesSentNewestFirstAreBothIntegrated) {
  // k+1 = 3 then k = 2, each half its own topic, under every interleaving with the ticks that
  // keeps each half until a tick takes it (the old stage lost both frames in the third one).
  struct Order {
    const char* name;
    std::vector<std::string> steps;  // "o3": observation 3; "p3": its embeddings; "t": a tick
    Seqs integrated;
  };
  const std::vector<Order> orders = {
      {"pairs arrive together", {"o3", "p3", "t", "o2", "p2", "t"}, {1, 3, 2}},
      {"observations first", {"o3", "t", "o2", "t", "p3", "t", "p2", "t"}, {1, 3, 2}},
      {"the CI race", {"o3", "t", "o2", "p3", "t", "p2", "t"}, {1, 3, 2}},
      {"embeddings in frame order", {"o3", "t", "o2", "t", "p2", "t", "p3", "t"}, {1, 2, 3}},
      {"two pairs complete in one tick", {"o3", "t", "p2", "t", "o2", "p3", "t"}, {1, 2, 3}},
  };
  for (const Order& order : orders) {
    SCOPED_TRACE(order.name);
    PairingRig r;
    r.frame(1);
    ASSERT_EQ(r.tick(), Seqs{1});
    for (const std::string& step : order.steps) {
      if (step == "t") {
        (void)r.tick();
      } else {
        const std::uint64_t seq = std::stoull(step.substr(1));
        step[0] == 'o' ? r.observation(seq) : r.embeddings(seq);
      }
    }
    EXPECT_EQ(r.integrated, order.integrated);
    EXPECT_EQ(r.lost(), 0u);
    EXPECT_EQ(r.dropped(), 0u);
    // And the stream goes on.
    r.frame(4);
    EXPECT_EQ(r.tick(), Seqs{4});
  }
}

TEST(IntegratePairing, AHalfWhosePartnerNeverComesIsGivenUpCountedAndBlocksNothing) {
  PairingRig r;
  r.frame(1);
  ASSERT_EQ(r.tick(), Seqs{1});
  r.observation(2);  // its embeddings never come
  EXPECT_TRUE(r.tick().empty());
  for (std::uint64_t s = 3; s <= 2 + IntegrateStage::kPairSlots; ++s) {
    r.frame(s);
    EXPECT_EQ(r.tick(), Seqs{s});
    EXPECT_EQ(r.lost(), 0u) << "given up too early, at frame " << s;
  }
  r.frame(3 + IntegrateStage::kPairSlots);
  EXPECT_EQ(r.tick(), Seqs{3 + IntegrateStage::kPairSlots});
  EXPECT_EQ(r.lost(), 1u);
  // Its partner, now too late to pair, is given up as well and integrates nothing.
  r.embeddings(2);
  EXPECT_TRUE(r.tick().empty());
  EXPECT_EQ(r.lost(), 2u);
}

TEST(IntegratePairing, WhenEverySlotIsTakenTheOldestHalfGivesWay) {
  PairingRig r;
  // Observations 1..kPairSlots+1 with no embeddings yet: the oldest gives way to the newest.
  for (std::uint64_t s = 1; s <= IntegrateStage::kPairSlots + 1; ++s) {
    r.observation(s);
    EXPECT_TRUE(r.tick().empty());
  }
  EXPECT_EQ(r.lost(), 1u);
  r.embeddings(1);  // the one given up: nothing to pair with (and held until it is too old)
  EXPECT_TRUE(r.tick().empty());
  for (std::uint64_t s = 2; s <= IntegrateStage::kPairSlots + 1; ++s) {
    r.embeddings(s);
    EXPECT_EQ(r.tick(), Seqs{s});
  }
}

TEST(IntegratePairing, ASourceThatRestartsItsNumberingIsIntegratedNotGivenUp) {
  PairingRig r;
  for (std::uint64_t s = 1; s <= 8; ++s) {
    r.frame(s);
    ASSERT_EQ(r.tick(), Seqs{s});
  }
  // The source restarts and counts from 1 again, stamping later than frame 8.
  for (std::uint64_t s = 1; s <= 6; ++s) {
    r.frame(s, static_cast<int>(s) + 8);
    EXPECT_EQ(r.tick(), Seqs{s});
  }
  EXPECT_EQ(r.lost(), 0u);
  // Whereas a frame far behind in number and older in time is given up (both halves).
  r.frame(2, 1);
  EXPECT_TRUE(r.tick().empty());
  EXPECT_EQ(r.lost(), 2u);
}

TEST(IntegratePairing, ACopyOfAHeldHalfReplacesIt) {
  PairingRig r;
  r.observation(1);
  EXPECT_TRUE(r.tick().empty());
  r.observation(1);  // a duplicate on the wire
  EXPECT_TRUE(r.tick().empty());
  r.embeddings(1);
  EXPECT_EQ(r.tick(), Seqs{1});
  EXPECT_EQ(r.lost(), 0u);
  r.frame(2);
  EXPECT_EQ(r.tick(), Seqs{2});
}

}  // namespace
}  // namespace divnav::graph
