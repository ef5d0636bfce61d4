// SIMULATION ONLY: sim -> encode -> integrate -> update -> query (S_comb) in lockstep on the
// in-process bus: S_comb for Q = {remote, table} peaks at the remote on the table, for
// Q = {remote, sofa} at the remote on the sofa; the encode stage keeps the observation's header and
// rejects malformed observations.
#include "divnav/graph/encode_stage.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/graph/integrate_stage.hpp"
#include "divnav/graph/query_stage.hpp"
#include "divnav/graph/update_stage.hpp"
#include "divnav/sim_stages/sim_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "io_stage_fixtures.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

struct Peak {
  double to_table_remote_m = 0.0;
  double to_sofa_remote_m = 0.0;
};

Peak combinedPeak(const std::vector<std::string>& queries) {
  const auto scene = testing::makeTwoRemotesRoom();
  SimStageConfig sc;
  sc.generate_episode = false;
  sc.start_pose = sim::AgentPose{0.6, 0.6, 0.0};
  auto sim_stage = SimStage::create("sim", sc, scene);
  EXPECT_TRUE(sim_stage.hasValue()) << sim_stage.status().toString();
  auto encode = makeSimEncodeStage("encode", scene, sim::SimEncoderConfig{});
  EXPECT_TRUE(encode.hasValue()) << encode.status().toString();
  // The test moves the camera between viewpoints metres apart (resetAgent below), which the
  // integrate stage would take for teleports: its jump check is off here.
  IntegrateStageConfig ic;
  ic.max_pose_jump_m = 0.0;
  IntegrateStage integrate("integrate", ic);
  auto update = UpdateStage::create("update", UpdateStageConfig{});
  EXPECT_TRUE(update.hasValue()) << update.status().toString();
  auto query = QueryStage::create("query", QueryStageConfig{});
  EXPECT_TRUE(query.hasValue()) << query.status().toString();

  Bus bus;
  std::vector<Stage*> stages = {sim_stage->get(), encode->get(), &integrate, update->get(),
                                query->get()};
  for (Stage* s : stages) EXPECT_TRUE(s->connect(bus).isOk()) << s->name();
  auto queries_out =
      *bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "test");
  auto patches_seen = *bus.subscribe<PatchEmbeddingsMsg>(
      topics::kPatchEmbeddings.name, topics::kPatchEmbeddings.kind, Delivery::kLatest);
  bus.freeze();
  runtime::SimulatedClock clock;
  LockstepExecutor exec(clock, 100'000'000);
  for (Stage* s : stages) exec.add(*s);
  EXPECT_TRUE(exec.start().isOk());

  // The text side of the same simulated space (a second encoder over the same scene).
  auto text = sim::SimVisionLanguageEncoder::create(*scene, sim::SimEncoderConfig{});
  EXPECT_TRUE(text.hasValue());
  {
    Loan<QuerySetMsg> q = queries_out.loan();
    EXPECT_TRUE(q);
    if (!q) return {};
    testing::fillQuerySet(*q, 1, queries, *text);
    queries_out.publish(std::move(q));
  }
  // Walk along the south and north sides looking at the midpoint between the remotes.
  for (const double y : {0.6, 3.4}) {
    for (double x = 0.6; x <= 5.4; x += 0.4) {
      EXPECT_TRUE(
          (*sim_stage)->resetAgent(sim::AgentPose{x, y, std::atan2(2.0 - y, 3.1 - x)}).isOk());
      exec.step();
      auto p = patches_seen.take();
      EXPECT_TRUE(p);
      if (p) {
        EXPECT_EQ(p->header.source_seq, (*sim_stage)->framesPublished());
      }
    }
  }
  for (int i = 0; i < 3; ++i) exec.step();  // let the last windows through
  EXPECT_EQ((*encode)->framesEncoded(), (*sim_stage)->framesPublished());
  EXPECT_EQ(integrate.framesIntegrated(), (*sim_stage)->framesPublished());
  EXPECT_GT((*update)->framesFused(), 20u)
      << "skipped " << (*update)->replayedSkipped() << " last " << (*update)->lastSourceSeq()
      << " size " << sizeof(UpdateStage);
  for (Stage* s : stages) EXPECT_EQ(s->health().snapshot().rejected, 0u) << s->name();

  const auto& comb = (*query)->engine().combined();
  EXPECT_FALSE(comb.empty());
  if (comb.empty()) return {};
  std::size_t best = 0;
  for (std::size_t c = 0; c < comb.size(); ++c) {
    if (comb[c] > comb[best]) best = c;
  }
  const GridGeometry grid = BeliefMapConfig::simulation().grid;
  const CellIndex cell = grid.fromLinear(static_cast<std::int32_t>(best));
  const Eigen::Vector3d p(grid.centerX(cell.ix), grid.centerY(cell.iy), 0.0);
  const auto flat = [](sim::Box b) {
    b.min_m.z() = 0.0;
    b.max_m.z() = 0.0;
    return b;
  };
  return {flat(scene->instances[5].bounds).distanceTo(p),
          flat(scene->instances[6].bounds).distanceTo(p)};
}

TEST(SimEncodePipeline, CombinedScorePeaksAtTheRemoteOnTheTable) {
  const Peak r = combinedPeak({"remote", "table"});
  EXPECT_LT(r.to_table_remote_m, 0.3);
  EXPECT_GT(r.to_sofa_remote_m, 1.5);
}

TEST(SimEncodePipeline, CombinedScorePeaksAtTheRemoteOnTheSofa) {
  const Peak r = combinedPeak({"remote", "sofa"});
  EXPECT_LT(r.to_sofa_remote_m, 0.3);
  EXPECT_GT(r.to_table_remote_m, 1.5);
}

TEST(EncodeStage, RejectsMalformedObservationsAndCopiesTheHeader) {
  const auto scene = testing::makeTwoRemotesRoom();
  auto encode = makeSimEncodeStage("encode", scene, sim::SimEncoderConfig{});
  ASSERT_TRUE(encode.hasValue());
  Bus bus;
  ASSERT_TRUE((*encode)->connect(bus).isOk());
  auto obs_out =
      *bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind, "test");
  auto patches = *bus.subscribe<PatchEmbeddingsMsg>(
      topics::kPatchEmbeddings.name, topics::kPatchEmbeddings.kind, Delivery::kQueue);
  bus.freeze();
  const auto send = [&](int w, int h, std::size_t depth_n, std::uint32_t label, std::uint64_t seq) {
    Loan<ObservationMsg> o = obs_out.loan();
    ASSERT_TRUE(o);
    o->header.source_seq = seq;
    o->header.source_stamp_ns = static_cast<std::int64_t>(seq) * 1000;
    o->width_px = w;
    o->height_px = h;
    o->intrinsics = CameraIntrinsics::fromHorizontalFov(w, h, 79.0);
    o->depth_m.assign(depth_n, 1.0f);
    o->labels.assign(static_cast<std::size_t>(w) * h, label);
    o->rgb.clear();
    obs_out.publish(std::move(o));
  };
  TickContext ctx;
  send(48, 48, 48 * 48 - 1, 6, 1);  // depth size wrong
  (*encode)->tick(ctx);
  send(48, 48, 48 * 48, 500, 2);  // label not in the scene
  (*encode)->tick(ctx);
  send(8, 8, 64, 6, 3);  // smaller than the 24x24 grid
  (*encode)->tick(ctx);
  EXPECT_EQ((*encode)->health().snapshot().rejected, 3u);
  EXPECT_FALSE(patches.take());
  send(48, 48, 48 * 48, 6, 4);
  (*encode)->tick(ctx);
  auto p = patches.take();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->header.source_seq, 4u);
  EXPECT_EQ(p->header.source_stamp_ns, 4000);
  EXPECT_EQ(p->rows, 24);
  EXPECT_EQ(p->dim, 768);
  EXPECT_TRUE(p->validate().isOk());
}

}  // namespace
}  // namespace divnav::graph
