// The five core stages co-located on one Bus, run in lockstep: the combined map they publish equals
// the in-process library computation bitwise; a restarted update stage reproduces the no-fault map;
// bad input is rejected and counted while the stages keep running.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "core_graph_fixture.hpp"
#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/graph/blend_stage.hpp"
#include "divnav/graph/integrate_stage.hpp"
#include "divnav/graph/query_stage.hpp"
#include "divnav/graph/select_stage.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/graph/update_stage.hpp"
#include "divnav/nav/path_follower.hpp"
#include "divnav/query/similarity_engine.hpp"
#include "synthetic_frames.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;
using namespace graph::testing;

// S_comb blended where the map is (the query stage) and by a blend stage of its own: both equal
// the library's bitwise, and so do the engine's and the readers' dense copies.
TEST(CoreStages, CombinedMapEqualsTheLibraryBitwise) {
  for (auto [query_count, blending] :
       {std::pair{1, Blending::kInQuery}, std::pair{3, Blending::kInQuery},
        std::pair{1, Blending::kBlendStage}, std::pair{3, Blending::kBlendStage}}) {
    SCOPED_TRACE(::testing::Message() << query_count << " queries, blend "
                                      << (blending == Blending::kInQuery ? "in query" : "stage"));
    Graph g(query_count, "", blending);
    g.publishQuery(query_count);
    constexpr int kFrames = 8;
    for (int k = 0; k < kFrames; ++k) {
      g.publishFrame(k);
      g.step();
      EXPECT_EQ(g.last_source_seq, static_cast<std::uint64_t>(k) + 1);  // through in one tick
    }
    const std::vector<float> ref = divnav::testing::sequenceCombined(kFrames, query_count);
    ASSERT_EQ(g.s_comb.size(), ref.size());
    int nonzero = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      ASSERT_EQ(g.s_comb[i], ref[i]) << "cell " << i;
      nonzero += ref[i] != 0.0f;
    }
    EXPECT_GT(nonzero, 100);  // the frames really observed part of the map
    if (g.blend) {
      EXPECT_EQ(g.blend->combined(), ref);
    }
    EXPECT_EQ(g.query->engine().combined(), ref);
    EXPECT_EQ(g.update->framesFused(), static_cast<std::uint64_t>(kFrames));
    EXPECT_EQ(g.select.combined(), ref);
    auto cands = g.candidates.take();
    ASSERT_TRUE(cands);  // select ran on layers + S_comb + pose
    EXPECT_EQ(cands->query_id, 1u);
    for (const Stage* s : g.stages()) {
      EXPECT_EQ(s->health().snapshot().rejected, 0u) << s->name();
      EXPECT_EQ(s->health().snapshot().dropped, 0u) << s->name();
    }
  }
}

TEST(CoreStages, BadInputIsRejectedCountedAndTheGraphKeepsRunning) {
  Graph g(2);
  g.publishQuery(2);
  g.publishFrame(0);
  g.step();
  // Wrong depth size, a non-rigid pose, NaN patches, wrong patch dim, a non-unit query.
  {
    Loan<ObservationMsg> o = g.obs.loan();
    fillObservation(frame(1), 2, must(o));
    o->depth_m.pop_back();
    g.obs.publish(std::move(o));
    g.step();
  }
  {
    Loan<ObservationMsg> o = g.obs.loan();
    fillObservation(frame(1), 3, must(o));
    o->T_W_C(0, 0) = 2.0;
    g.obs.publish(std::move(o));
    g.step();
  }
  {
    Loan<PatchEmbeddingsMsg> p = g.patches.loan();
    fillPatches(frame(1), 4, must(p));
    p->data[5] = NAN;
    g.patches.publish(std::move(p));
    g.step();
  }
  {
    Loan<PatchEmbeddingsMsg> p = g.patches.loan();
    fillPatches(frame(1), 5, must(p));
    p->dim = 8;
    p->data.resize(static_cast<std::size_t>(p->rows) * p->cols * 8);
    g.patches.publish(std::move(p));
    g.step();
  }
  {
    Loan<QuerySetMsg> q = g.qset.loan();
    must(q).query_id = 2;
    q->texts = {"a"};
    q->embedding_dim = kDim;
    q->embeddings.assign(kDim, 1.0f);  // norm 4
    g.qset.publish(std::move(q));
    g.step();
  }
  EXPECT_EQ(g.integrate.health().snapshot().rejected, 4u);
  EXPECT_EQ(g.query->health().snapshot().rejected, 1u);
  EXPECT_EQ(g.update->framesFused(), 1u);  // nothing bad reached the map
  // Still running: a good frame goes through.
  g.publishFrame(1);
  g.step();
  EXPECT_EQ(g.update->framesFused(), 2u);
  EXPECT_EQ(g.last_source_seq, 2u);
}

TEST(CoreStages, ATeleportingPoseIsRejectedUntilItHoldsForThreeFrames) {
  Graph g(2);
  g.publishQuery(2);
  g.publishFrame(0);
  g.step();
  // Frame 1's content with the camera moved by dx metres.
  auto moved = [&](std::uint64_t seq, double dx) {
    Loan<ObservationMsg> o = g.obs.loan();
    fillObservation(frame(1), seq, must(o));
    o->T_W_C(0, 3) += dx;
    g.obs.publish(std::move(o));
    Loan<PatchEmbeddingsMsg> p = g.patches.loan();
    fillPatches(frame(1), seq, must(p));
    g.patches.publish(std::move(p));
    g.step();
  };
  moved(2, 50.0);
  EXPECT_EQ(g.integrate.health().snapshot().rejected, 1u);
  moved(3, 50.2);
  EXPECT_EQ(g.integrate.health().snapshot().rejected, 2u);
  EXPECT_EQ(g.update->framesFused(), 1u);
  moved(4, 50.4);  // the third in a row where the others were: relocalised, integrated
  EXPECT_EQ(g.integrate.health().snapshot().rejected, 2u);
  EXPECT_EQ(g.update->framesFused(), 2u);
  moved(5, 0.0);  // back where it started: 50 m from the last integrated frame
  EXPECT_EQ(g.integrate.health().snapshot().rejected, 3u);
  moved(6, 50.6);  // a step on from the relocalised position is fine
  EXPECT_EQ(g.update->framesFused(), 3u);
}

// Measurements as the integrate stage would have published them (the durable stream's content).
std::vector<CellMeasurementsMsg> measurementStream(int frames) {
  const BeliefMapConfig cfg = smallMap();
  FeatureIntegrator integrator(cfg.grid, kDim, IntegrationConfig::simulation());
  std::vector<CellMeasurementsMsg> out(frames);
  for (int k = 0; k < frames; ++k) {
    EXPECT_TRUE(integrator.integrate(frame(k).input, out[k].cells).isOk());
    out[k].header.source_seq = static_cast<std::uint64_t>(k) + 1;
    out[k].grid_size_x = cfg.grid.size_x;
    out[k].grid_size_y = cfg.grid.size_y;
    out[k].cell_size_m = cfg.grid.cell_size_m;
  }
  return out;
}

struct UpdateHarness {
  explicit UpdateHarness(const std::string& checkpoint) {
    stage = std::move(*UpdateStage::create("update", updateConfig(checkpoint)));
    in = *bus.advertise<CellMeasurementsMsg>(topics::kCellMeasurements.name,
                                             topics::kCellMeasurements.kind, "test");
    EXPECT_TRUE(stage->connect(bus).isOk());
    EXPECT_TRUE(stage->start().isOk());
  }
  void feed(const CellMeasurementsMsg& m) {
    Loan<CellMeasurementsMsg> l = in.loan();
    must(l) = m;
    in.publish(std::move(l));
    stage->tick(TickContext{});
  }
  Bus bus;
  Publisher<CellMeasurementsMsg> in;
  std::unique_ptr<UpdateStage> stage;
};

void expectSameMap(const BeliefMap& a, const BeliefMap& b) {
  std::vector<float> va, vb;
  a.densePrecision(va);
  b.densePrecision(vb);
  EXPECT_EQ(va, vb);
  a.denseObstacle(va);
  b.denseObstacle(vb);
  EXPECT_EQ(va, vb);
  std::vector<float> fa(kDim), fb(kDim);
  for (int i = 0; i < a.grid().cellCount(); ++i) {
    a.feature(a.grid().fromLinear(i), fa);
    b.feature(b.grid().fromLinear(i), fb);
    ASSERT_EQ(fa, fb) << "cell " << i;
  }
}

TEST(UpdateStage, CrashAndRestartReproducesTheNoFaultMap) {
  const auto stream = measurementStream(8);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("divnav_update_restart_" + std::to_string(::getpid()) + ".ckpt.d"))
                               .string();
  std::filesystem::remove_all(path);
  UpdateHarness reference("");
  for (const auto& m : stream) reference.feed(m);

  {
    UpdateHarness first(path);
    for (int k = 0; k < 5; ++k) first.feed(stream[k]);
    // The writer commits off the tick: wait until the fifth frame's batch is on disk.
    const CheckpointWriter* w = first.stage->checkpointWriter();
    ASSERT_NE(w, nullptr);
    for (int i = 0; i < 10'000 && w->committedBatch() < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_EQ(w->committedBatch(), 5u);
    // Crash: destroyed without stop(); what was committed is on disk.
  }
  {
    UpdateHarness second(path);
    EXPECT_EQ(second.stage->lastSourceSeq(), 5u);
    // The durable stream replays what it still holds (frames 3..8); 3..5 are already in the map.
    for (int k = 2; k < 8; ++k) second.feed(stream[k]);
    EXPECT_EQ(second.stage->replayedSkipped(), 3u);
    EXPECT_EQ(second.stage->framesFused(), 3u);
    expectSameMap(second.stage->map(), reference.stage->map());
  }  // its checkpoint writer is gone: nothing writes into the folder any more
  std::filesystem::remove_all(path);

  // Without skipping (no stream position) the replay would fuse frames twice: the check is real.
  UpdateHarness doubled("");
  for (int k = 0; k < 5; ++k) doubled.feed(stream[k]);
  std::vector<float> a, b;
  doubled.stage->map().densePrecision(a);
  for (int k = 2; k < 8; ++k) {
    CellMeasurementsMsg m = stream[k];
    m.header.source_seq += 100;  // look new
    doubled.feed(m);
  }
  doubled.stage->map().densePrecision(a);
  reference.stage->map().densePrecision(b);
  EXPECT_NE(a, b);
}

// A frame reordered on the way (it comes after a newer one) is fused then and counted stale,
// never dropped as if it were a replay; a second copy of it, or of any fused frame, is skipped.
TEST(UpdateStage, AFrameThatComesAfterANewerOneIsFusedLateNotDropped) {
  const auto stream = measurementStream(6);
  UpdateHarness in_order("");
  for (const auto& m : stream) in_order.feed(m);
  UpdateHarness h("");
  for (int k : {0, 2, 1, 3, 5, 4}) h.feed(stream[k]);  // 3 before 2, 6 before 5
  EXPECT_EQ(h.stage->lateFused(), 2u);
  EXPECT_EQ(h.stage->framesFused(), 6u);
  EXPECT_EQ(h.stage->replayedSkipped(), 0u);
  EXPECT_EQ(h.stage->lastSourceSeq(), 6u);
  EXPECT_EQ(h.stage->health().snapshot().stale, 2u);
  // Every frame's cells are in: the same precision everywhere as in order (sums of the same
  // positive numbers, up to rounding).
  std::vector<float> a, b;
  h.stage->map().densePrecision(a);
  in_order.stage->map().densePrecision(b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-4f * (1.0f + b[i])) << i;
  // Copies of a late-fused frame and of an in-order one are skipped.
  h.feed(stream[1]);
  h.feed(stream[4]);
  h.feed(stream[3]);
  EXPECT_EQ(h.stage->replayedSkipped(), 3u);
  EXPECT_EQ(h.stage->framesFused(), 6u);
}

TEST(UpdateStage, ASourceThatRestartsItsNumberingIsFusedNotSkippedAsAReplay) {
  auto stream = measurementStream(8);
  for (std::size_t k = 0; k < stream.size(); ++k) {
    stream[k].header.source_stamp_ns = static_cast<std::int64_t>(k + 1) * 625'000'000;
  }
  UpdateHarness h("");
  for (int k = 0; k < 5; ++k) h.feed(stream[k]);
  // A replay (an old frame, its old stamp) is skipped.
  h.feed(stream[2]);
  EXPECT_EQ(h.stage->replayedSkipped(), 1u);
  // So is the newest frame sent again with a new stamp (the wire-duplicate fault scenario).
  CellMeasurementsMsg again = stream[4];
  again.header.source_stamp_ns += 5'000'000;
  h.feed(again);
  EXPECT_EQ(h.stage->replayedSkipped(), 2u);
  EXPECT_EQ(h.stage->sourceRestarts(), 0u);
  // The source restarts and numbers its next frames from 1 again, stamped later.
  for (int k = 5; k < 8; ++k) {
    CellMeasurementsMsg m = stream[k];
    m.header.source_seq = static_cast<std::uint64_t>(k) - 4;
    h.feed(m);
  }
  EXPECT_EQ(h.stage->sourceRestarts(), 1u);
  EXPECT_EQ(h.stage->framesFused(), 8u);
  EXPECT_EQ(h.stage->replayedSkipped(), 2u);
  EXPECT_EQ(h.stage->lastSourceSeq(), 3u);
  // A copy of a frame of the new numbering is skipped as before.
  CellMeasurementsMsg copy = stream[7];
  copy.header.source_seq = 3;
  h.feed(copy);
  EXPECT_EQ(h.stage->replayedSkipped(), 3u);
  EXPECT_EQ(h.stage->framesFused(), 8u);
}

// Issue 10, defect 4: the mission found no goal left and resets the search within the query, as
// OneMap does; the count rides on the frames (header.search_epoch: mission action -> sim ->
// frame), so C is reset before the first frame with a larger count of the current query, once.
TEST(UpdateStage, ResetsTheSearchedMapWhenTheFramesSearchEpochGrows) {
  const auto stream = measurementStream(8);
  UpdateHarness h("");
  UpdateHarness plain("");  // the same frames, never reset
  for (UpdateHarness* u : {&h, &plain}) {
    auto qpub = *u->bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "t");
    Loan<QuerySetMsg> q = qpub.loan();
    must(q).query_id = 1;
    qpub.publish(std::move(q));
  }
  auto checkedSum = [](UpdateHarness& u) {
    std::vector<float> c;
    u.stage->map().denseCheckedPrecision(c);
    double sum = 0.0;
    for (float v : c) sum += v;
    return sum;
  };
  auto feed = [&](int k, std::uint64_t query, std::uint32_t search) {
    CellMeasurementsMsg m = stream[k];
    m.header.query_epoch = query;
    m.header.search_epoch = search;
    h.feed(m);
    m.header.search_epoch = 0;
    plain.feed(m);
  };
  for (int k = 0; k < 3; ++k) feed(k, 1, 0);
  const double before = checkedSum(h);
  ASSERT_GT(before, 0);
  EXPECT_EQ(before, checkedSum(plain));
  feed(3, 1, 1);  // the first frame after the reset: C holds that frame only
  const double after_reset = checkedSum(h);
  EXPECT_GT(after_reset, 0);
  EXPECT_LT(after_reset, checkedSum(plain));
  EXPECT_GT(h.stage->map().counts().explored, 0);  // E stays
  EXPECT_EQ(h.stage->map().counts().explored, plain.stage->map().counts().explored);
  feed(4, 1, 1);  // the same count: already done, C grows again
  const double grown = checkedSum(h);
  EXPECT_GT(grown, after_reset);
  feed(5, 2, 7);  // a frame of another query (its set not here): not this query's count
  EXPECT_GE(checkedSum(h), grown);
  feed(6, 1, 2);  // the next reset
  EXPECT_LT(checkedSum(h), grown);
}

}  // namespace
}  // namespace divnav::graph

namespace divnav::graph {
namespace {

// A bad config is an error the caller sees: connect() refuses it (it is never replaced by the
// defaults and run).
TEST(StageConfigs, ABadNavConfigIsRefusedByConnect) {
  for (int which = 0; which < 3; ++which) {
    SelectStageConfig c;
    if (which == 0) c.frontier.bfs_radius_m = -1.0;
    if (which == 1) c.cluster.min_cluster_cells = 0;
    if (which == 2) c.goal.stuck_frames = 0;
    SelectStage select("select", c);
    dataflow::Bus bus;
    EXPECT_EQ(select.connect(bus).code(), ErrorCode::kInvalidArgument) << which;
  }
  SelectStage good("select", SelectStageConfig{});
  dataflow::Bus bus;
  EXPECT_TRUE(good.connect(bus).isOk());

  nav::PathFollower follower;
  nav::FollowerConfig bad;
  bad.lookahead_m = -0.5;
  const double before = follower.config().lookahead_m;
  EXPECT_EQ(follower.setConfig(bad).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(follower.config().lookahead_m, before);  // unchanged
}

// The query stage blends S_comb by default; `combine: false` leaves it to a blend stage. The two
// never both publish it: one process refuses a second producer of combined_map.
TEST(StageConfigs, QueryBlendsByDefaultAndABlendStageBesideItIsRefused) {
  StageRegistry r;
  ASSERT_TRUE(registerCoreStages(r).isOk());
  const std::string map = "map: {size_x: 64, size_y: 64, feature_dim: 8}";
  EXPECT_FALSE(r.create("query", YAML::Load("{alpha: 1.5, " + map + "}")).hasValue());
  EXPECT_FALSE(r.create("query", YAML::Load("{combine: maybe, " + map + "}")).hasValue());
  QueryStageConfig bad;
  bad.alpha = -0.1f;
  EXPECT_EQ(QueryStage::create("query", bad).status().code(), ErrorCode::kInvalidArgument);

  for (bool combine : {true, false}) {
    auto query = r.create("query", YAML::Load(std::string("{combine: ") +
                                              (combine ? "true" : "false") + ", " + map + "}"));
    ASSERT_TRUE(query.hasValue()) << query.status().toString();
    auto blend = r.create("blend", YAML::Load("{alpha: 0.9}"));
    ASSERT_TRUE(blend.hasValue());
    dataflow::Bus bus;
    ASSERT_TRUE((*query)->connect(bus).isOk());
    EXPECT_EQ((*blend)->connect(bus).isOk(), !combine) << combine;
    const auto* topic = bus.topic<MapWindowMsg>(topics::kCombined.name);
    ASSERT_NE(topic, nullptr);
    EXPECT_EQ(topic->producer(), combine ? "query" : "blend");
  }
}

// Found by the layout_yaml fuzz target (test/fuzz/corpus/layout_yaml/crash-non-scalar-key): a key
// that is a list, a map or null made ConfigFields::finish() throw out of the parser.
TEST(StageConfigs, AKeyThatIsNotANameIsAClearError) {
  StageRegistry r;
  ASSERT_TRUE(registerCoreStages(r).isOk());
  for (const char* config : {"{[a, b]: 1}", "{{x: 1}: 2}", "{: 3}", "{&a : 4}"}) {
    auto stage = r.create("blend", YAML::Load(config));
    ASSERT_FALSE(stage.hasValue()) << config;
    EXPECT_EQ(stage.status().code(), ErrorCode::kInvalidArgument) << config;
    EXPECT_NE(stage.status().message().find("key"), std::string::npos) << config;
  }
  ConfigFields f(YAML::Load("{alpha: 1, [x]: 2}"), "test");
  float alpha = 0.0f;
  EXPECT_TRUE(f.get("alpha", alpha).isOk());
  EXPECT_FALSE(f.finish().isOk());
}

}  // namespace
}  // namespace divnav::graph
