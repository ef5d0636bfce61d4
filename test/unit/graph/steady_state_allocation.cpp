// Steady state of the co-located graph: once every pooled message and scratch buffer has grown to
// its working size, a tick makes no heap allocation (house rule for hot paths): the core stages
// (integrate -> update -> query (blending S_comb) -> select), with the checkpoint writer at work,
// and the stages around them in an episode (sim, encode, detect, mission). Counts every malloc of
// the process, every thread (nosan).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core_graph_fixture.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/detect_stage.hpp"
#include "divnav/graph/encode_stage.hpp"
#include "divnav/graph/mission_stage.hpp"
#include "divnav/graph/validate_stage.hpp"
#include "divnav/sim_stages/sim_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "malloc_counter.hpp"
#include "sim_test_scenes.hpp"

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
    for (dataflow::Stage* st : g.stages()) {
      divnav::testing::CountAllocations count;
      st->tick(dataflow::TickContext{});
      const long n = count.count();
      EXPECT_EQ(n, 0) << st->name() << " allocated in frame " << k;
    }
    while (auto m = g.combined.take()) g.last_source_seq = m->header.source_seq;
  }
}

TEST(SteadyState, CheckpointsAreWrittenWithoutAllocatingInTheTickOrTheWriter) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("divnav_alloc_ckpt_" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove_all(dir);
  {
    Graph g(3, dir);
    g.publishQuery(3);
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
    const CheckpointWriter* w = g.update->checkpointWriter();
    ASSERT_NE(w, nullptr);
    for (int round = 0; round < 2; ++round) {
      for (int k = 0; k < kRound; ++k) {
        publish(k);
        g.step();
      }
    }
    // Let the writer commit what the warm-up published (one batch per frame).
    for (int i = 0; i < 10'000 && w->committedBatch() < 2u * kRound; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_EQ(w->committedBatch(), 2u * kRound);
    const std::uint64_t commits_before = w->commits();
    long allocations = 0;
    for (int k = 0; k < kRound; ++k) {
      publish(k);
      divnav::testing::CountAllocations count;
      g.step();
      // The writer's work for this frame, inside the count as well: tile files, the index.
      for (int i = 0; i < 5'000 && w->commits() < commits_before + k + 1; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      allocations += count.count();
    }
    EXPECT_EQ(w->commits(), commits_before + kRound);  // one commit per frame (checkpoint_every 1)
    EXPECT_EQ(w->failures(), 0u);
    EXPECT_EQ(allocations, 0);
  }
  std::filesystem::remove_all(dir);
}

TEST(SteadyState, TheSimEncodeDetectAndMissionStagesDoNotAllocateOnceWarm) {
  // A whole episode graph in a small room (lockstep, as divnav eval runs it): after warm-up the
  // sim, encode, detect and mission ticks allocate nothing; with a non-proximity relation
  // (issue 17: operators, evidence, whole S_comb windows each frame) the query tick neither.
  for (const bool relation : {false, true}) {
    SCOPED_TRACE(relation ? "with a relation" : "without relations");
    auto scene = std::make_shared<const sim::Scene>(sim::testing::makeTwoRemotesRoom());
    BeliefMapConfig map = BeliefMapConfig::simulation();
    map.grid = {160, 160, 0.1};
    map.feature_dim = 32;
    SimStageConfig sc;
    sc.generate_episode = false;
    sc.start_pose = sim::AgentPose{3.0, 3.2, -1.5707963};
    sc.renderer.camera.width_px = 96;
    sc.renderer.camera.height_px = 96;
    auto simst = std::move(*SimStage::create("sim", sc, scene));
    sim::SimEncoderConfig enc;
    enc.space.dim = map.feature_dim;
    DecomposeStageConfig dc;
    dc.synchronous = true;
    auto decompose = std::move(*makeSimDecomposeStage("decompose", dc, scene, enc));
    ValidateStageConfig vc;
    vc.synchronous = true;
    auto validate =
        std::move(*makeSimValidateStage("validate", vc, scene, sim::SimValidatorConfig{}));
    auto encode = std::move(*makeSimEncodeStage("encode", scene, enc));
    auto detect = std::move(
        *makeSimDetectStage("detect", DetectStageConfig{}, scene, sim::SimDetectorConfig{}));
    IntegrateStage integrate("integrate",
                             IntegrateStageConfig{map, IntegrationConfig::simulation()});
    UpdateStageConfig uc;
    uc.map = map;
    auto update = std::move(*UpdateStage::create("update", uc));
    QueryStageConfig qc;
    qc.map = map;
    qc.full_refresh_ticks = 8;
    auto query = std::move(*QueryStage::create("query", qc));
    SelectStageConfig selc;
    selc.map = map;
    SelectStage select("select", selc);
    MissionStageConfig mc;
    mc.map = map;
    // A target that is never found keeps the mission searching (the steady state of a search).
    mc.instructions = {relation ? "find the piano not in the kitchen" : "find the piano"};
    mc.mission.step_budget = 100000;
    mc.unsatisfiable.enabled = false;  // keep searching (this test is about the steady state)
    MissionStage mission("mission", mc);
    dataflow::Bus bus;
    std::vector<dataflow::Stage*> stages = {
        simst.get(), decompose.get(), validate.get(), encode.get(), detect.get(),
        &integrate,  update.get(),    query.get(),    &select,      &mission};
    for (dataflow::Stage* st : stages) ASSERT_TRUE(st->connect(bus).isOk()) << st->name();
    bus.freeze();
    runtime::SimulatedClock clock;
    dataflow::LockstepExecutor exec(clock, 100'000'000);
    for (dataflow::Stage* st : stages) exec.add(*st);
    ASSERT_TRUE(exec.start().isOk());
    for (int i = 0; i < 300; ++i) exec.step();  // warm-up: the room is explored, buffers grown
    std::vector<dataflow::Stage*> counted = {simst.get(), encode.get(), detect.get(), &mission};
    if (relation) {
      counted.push_back(query.get());
      ASSERT_TRUE(query->evidence().valid);  // the relation is applied
    }
    for (dataflow::Stage* st : counted) {
      long n = 0;
      for (int i = 0; i < 20; ++i) {
        // Every stage ticks in graph order; only the one under test is counted.
        for (dataflow::Stage* other : stages) {
          if (other != st) {
            other->tick(dataflow::TickContext{});
            continue;
          }
          divnav::testing::CountAllocations count;
          st->tick(dataflow::TickContext{});
          n += count.count();
        }
      }
      EXPECT_EQ(n, 0) << st->name() << " allocated " << n << " times in 20 ticks";
    }
    EXPECT_GT(simst->actionsApplied(), 300u);
    exec.stop();
  }
}

}  // namespace
}  // namespace divnav::graph
