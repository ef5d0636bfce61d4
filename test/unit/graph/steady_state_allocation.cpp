// Steady state of the co-located core graph: once every pooled message and scratch buffer has
// grown to its working size, a tick of integrate -> update -> query -> blend -> select makes no
// heap allocation (house rule for hot paths). Counts every malloc of the process (nosan).
#include <gtest/gtest.h>

#include "core_graph_fixture.hpp"
#include "malloc_counter.hpp"

namespace divnav::graph {
namespace {

using namespace graph::testing;

TEST(SteadyState, ATickOfTheCoreGraphDoesNotAllocate) {
  Graph g(3);
  g.publishQuery(3);
  // The same 8 viewpoints again and again: the map's tiles exist after the first round and every
  // pooled buffer has held its largest message after the second.
  constexpr int kRound = 8;
  std::uint64_t seq = 1;
  std::vector<divnav::testing::SyntheticFrame> frames;
  for (int k = 0; k < kRound; ++k) frames.push_back(frame(k));
  auto publish = [&](int k) {
    dataflow::Loan<dataflow::ObservationMsg> o = g.obs.loan();
    fillObservation(frames[k], seq, must(o));
    g.obs.publish(std::move(o));
    dataflow::Loan<dataflow::PatchEmbeddingsMsg> p = g.patches.loan();
    fillPatches(frames[k], seq, must(p));
    g.patches.publish(std::move(p));
    ++seq;
  };
  for (int round = 0; round < 2; ++round) {
    for (int k = 0; k < kRound; ++k) {
      publish(k);
      g.step();
    }
  }
  long allocations = 0;
  for (int k = 0; k < kRound; ++k) {
    publish(k);  // filling the input messages is the sensor's business, not counted
    {
      divnav::testing::CountAllocations count;
      g.step();
      allocations += count.count();
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(g.last_source_seq, seq - 1);  // the graph did run every frame
  EXPECT_EQ(g.update->framesFused(), 3u * kRound);
  // Per stage, to say who allocates if the total is not zero.
  for (int k = 0; k < kRound; ++k) {
    publish(k);
    for (dataflow::Stage* st : std::initializer_list<dataflow::Stage*>{
             &g.integrate, g.update.get(), g.query.get(), &g.blend, &g.select}) {
      divnav::testing::CountAllocations count;
      st->tick(dataflow::TickContext{});
      const long n = count.count();
      EXPECT_EQ(n, 0) << st->name() << " allocated in frame " << k;
    }
    while (auto m = g.combined.take()) g.last_source_seq = m->header.source_seq;
  }
}

}  // namespace
}  // namespace divnav::graph
