// SIMULATION ONLY: the simulator stage in lockstep: determinism, actions and collisions, bad
// actions rejected, ground truth and resets.
#include "divnav/sim_stages/sim_stage.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "divnav/dataflow/detections_msg.hpp"
#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/stage_thread.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "io_stage_fixtures.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

constexpr std::int64_t kPeriodNs = 100'000'000;

/// A bus with the sim stage, an action publisher and observation / ground-truth readers.
struct SimRig {
  explicit SimRig(std::unique_ptr<SimStage> s) : stage(std::move(s)), exec(clock, kPeriodNs) {
    EXPECT_TRUE(stage->connect(bus).isOk());
    actions = *bus.advertise<ActionMsg>(topics::kAction.name, topics::kAction.kind, "test");
    observations = *bus.subscribe<ObservationMsg>(topics::kObservation.name,
                                                  topics::kObservation.kind, Delivery::kLatest);
    truth = *bus.subscribe<GroundTruthMsg>(topics::kGroundTruth.name, topics::kGroundTruth.kind,
                                           Delivery::kLatest);
    bus.freeze();
    exec.add(*stage);
    EXPECT_TRUE(exec.start().isOk());
  }
  void send(ActionKind kind, double v = 0, double w = 0, double dt = 0, std::uint64_t query = 0,
            std::uint32_t search = 0) {
    Loan<ActionMsg> a = actions.loan();
    ASSERT_TRUE(a);
    a->header.query_epoch = query;
    a->header.search_epoch = search;
    a->action_id = ++action_id;
    a->kind = kind;
    a->linear_mps = v;
    a->angular_radps = w;
    a->duration_s = dt;
    actions.publish(std::move(a));
  }
  runtime::SimulatedClock clock;
  Bus bus;
  std::unique_ptr<SimStage> stage;
  LockstepExecutor exec;
  Publisher<ActionMsg> actions;
  Subscription<ObservationMsg> observations;
  Subscription<GroundTruthMsg> truth;
  std::uint64_t action_id = 0;
};

SimStageConfig smallCamera() {
  SimStageConfig c;
  c.renderer.camera.width_px = 64;
  c.renderer.camera.height_px = 64;
  return c;
}

std::unique_ptr<SimStage> roomStage(sim::AgentPose start) {
  SimStageConfig c = smallCamera();
  c.generate_episode = false;
  c.start_pose = start;
  auto s = SimStage::create("sim", c, testing::makeTwoRemotesRoom());
  EXPECT_TRUE(s.hasValue()) << s.status().toString();
  return std::move(*s);
}

TEST(SimStage, SameSeedGivesIdenticalObservations) {
  std::vector<std::vector<float>> depth[2];
  std::vector<std::vector<std::uint32_t>> labels[2];
  std::vector<std::vector<std::uint8_t>> rgb[2];
  for (int run = 0; run < 2; ++run) {
    SimStageConfig c = smallCamera();
    c.scene.seed = 17;
    c.renderer.depth_noise_std_per_m = 0.01;
    c.renderer.dropout_probability = 0.01;
    auto s = SimStage::create("sim", c);
    ASSERT_TRUE(s.hasValue()) << s.status().toString();
    SimRig rig(std::move(*s));
    ASSERT_TRUE(rig.stage->episode().has_value());
    const ActionKind script[] = {ActionKind::kTurnLeft,    ActionKind::kMoveForward,
                                 ActionKind::kMoveForward, ActionKind::kTurnRight,
                                 ActionKind::kMoveForward, ActionKind::kStop};
    for (ActionKind k : script) {
      rig.send(k);
      rig.exec.step();
      auto o = rig.observations.take();
      ASSERT_TRUE(o);
      EXPECT_EQ(o->header.source_seq, rig.stage->framesPublished());
      EXPECT_TRUE(o->validate().isOk());
      depth[run].push_back(o->depth_m);
      labels[run].push_back(o->labels);
      rgb[run].push_back(o->rgb);
    }
  }
  ASSERT_EQ(depth[0].size(), depth[1].size());
  for (std::size_t i = 0; i < depth[0].size(); ++i) {
    // Bitwise: NaN never occurs (+inf beyond range, 0 dropouts), so == is exact equality.
    EXPECT_EQ(depth[0][i], depth[1][i]) << "frame " << i;
    EXPECT_EQ(labels[0][i], labels[1][i]) << "frame " << i;
    EXPECT_EQ(rgb[0][i], rgb[1][i]) << "frame " << i;
  }
  // And the frames do change as the agent moves.
  EXPECT_NE(labels[0][0], labels[0][2]);
}

TEST(SimStage, HeadersCountFramesAndCarrySimulatedTime) {
  SimRig rig(roomStage({3.0, 1.0, 0.0}));
  const std::int64_t t0 = rig.clock.nowNs();
  for (std::uint64_t i = 1; i <= 3; ++i) {
    rig.exec.step();
    auto o = rig.observations.take();
    ASSERT_TRUE(o);
    EXPECT_EQ(o->header.source_seq, i);
    EXPECT_EQ(o->header.source_stamp_ns, t0 + static_cast<std::int64_t>(i - 1) * kPeriodNs);
    EXPECT_EQ(o->frame_id, "sim_camera");
    EXPECT_FALSE(o->labels.empty());
  }
}

// The query and the search in force travel mission action -> frame header, so every stage sees a
// frame with the same query and the same search (C reset count) as in lockstep.
TEST(SimStage, FramesCarryTheQueryAndSearchOfTheLastAction) {
  SimRig rig(roomStage({3.0, 1.0, 0.0}));
  auto next = [&] {
    rig.exec.step();
    auto o = rig.observations.take();
    EXPECT_TRUE(o);
    using Epochs = std::pair<std::uint64_t, std::uint32_t>;
    return o ? Epochs{o->header.query_epoch, o->header.search_epoch} : Epochs{0, 0};
  };
  EXPECT_EQ(next(), (std::pair<std::uint64_t, std::uint32_t>{0, 0}));
  rig.send(ActionKind::kTurnLeft, 0, 0, 0, 1, 0);
  EXPECT_EQ(next(), (std::pair<std::uint64_t, std::uint32_t>{1, 0}));
  rig.send(ActionKind::kTurnLeft, 0, 0, 0, 1, 2);
  EXPECT_EQ(next(), (std::pair<std::uint64_t, std::uint32_t>{1, 2}));
  rig.send(ActionKind::kTurnLeft, 0, 0, 0, 1, 1);  // an older count does not go back
  EXPECT_EQ(next(), (std::pair<std::uint64_t, std::uint32_t>{1, 2}));
  rig.send(ActionKind::kTurnLeft, 0, 0, 0, 2, 0);  // a new query starts its searches at 0
  EXPECT_EQ(next(), (std::pair<std::uint64_t, std::uint32_t>{2, 0}));
  rig.send(ActionKind::kTurnLeft, 0, 0, 0, 1, 5);  // a late action of the old query: ignored
  EXPECT_EQ(next(), (std::pair<std::uint64_t, std::uint32_t>{2, 0}));
}

TEST(SimStage, ActionsMoveTheAgentAndWallsStopIt) {
  // Facing +x from x = 3: the wall's inner face is at x = 5.95, the agent's radius 0.2.
  SimRig rig(roomStage({3.0, 0.8, 0.0}));
  rig.send(ActionKind::kMoveForward);
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pose().x_m, 3.25, 1e-9);
  EXPECT_NEAR(rig.stage->pathLength(), 0.25, 1e-9);
  rig.send(ActionKind::kTurnLeft);
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pose().yaw_rad, 15.0 * M_PI / 180.0, 1e-9);
  rig.send(ActionKind::kTurnRight);
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pose().yaw_rad, 0.0, 1e-9);
  for (int i = 0; i < 20; ++i) {
    rig.send(ActionKind::kMoveForward);
    rig.exec.step();
  }
  EXPECT_GT(rig.stage->collisions(), 0u);
  EXPECT_LE(rig.stage->pose().x_m, 5.95 - 0.2 + 1e-6);
  EXPECT_GT(rig.stage->pose().x_m, 5.6);
  EXPECT_LT(rig.stage->pathLength(), 3.0);
  // Velocity commands: turn around by 180 deg (2 x pi/2 rad/s for 1 s), then 0.5 m/s for 0.4 s.
  rig.send(ActionKind::kVelocity, 0.0, M_PI / 2, 1.0);
  rig.send(ActionKind::kVelocity, 0.0, M_PI / 2, 1.0);
  rig.exec.step();
  rig.exec.step();
  EXPECT_NEAR(std::abs(rig.stage->pose().yaw_rad), M_PI, 1e-6);
  const double x = rig.stage->pose().x_m;
  rig.send(ActionKind::kVelocity, 0.5, 0.0, 0.4);
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pose().x_m, x - 0.2, 1e-6);
  // The observation follows the pose.
  auto gt = rig.truth.take();
  ASSERT_TRUE(gt);
  EXPECT_NEAR(gt->agent_x_m, rig.stage->pose().x_m, 1e-12);
}

TEST(SimStage, OneActionPerTickTheRestWait) {
  SimRig rig(roomStage({3.0, 0.8, 0.0}));
  rig.send(ActionKind::kMoveForward);
  rig.send(ActionKind::kMoveForward);
  rig.exec.step();
  EXPECT_EQ(rig.stage->actionsApplied(), 1u);
  rig.exec.step();
  EXPECT_EQ(rig.stage->actionsApplied(), 2u);
  EXPECT_NEAR(rig.stage->pose().x_m, 3.5, 1e-9);
}

TEST(SimStage, LatestActionOnlyAppliesTheNewestAndSupersedesTheRest) {
  SimStageConfig c = smallCamera();
  c.generate_episode = false;
  c.start_pose = {3.0, 0.8, 0.0};
  c.latest_action_only = true;
  auto s = SimStage::create("sim", c, testing::makeTwoRemotesRoom());
  ASSERT_TRUE(s.hasValue()) << s.status().toString();
  SimRig rig(std::move(*s));
  rig.send(ActionKind::kMoveForward);  // late: superseded by the turn planned after it
  rig.send(ActionKind::kTurnLeft);
  rig.exec.step();
  EXPECT_EQ(rig.stage->actionsApplied(), 1u);
  EXPECT_NEAR(rig.stage->pose().x_m, 3.0, 1e-9);  // did not move forward
  EXPECT_GT(rig.stage->pose().yaw_rad, 0.0);      // turned left
  rig.exec.step();
  EXPECT_EQ(rig.stage->actionsApplied(), 1u);  // nothing left queued
}

TEST(SimStage, BadActionsAreRejectedAndCountedPoseUnchanged) {
  SimRig rig(roomStage({3.0, 0.8, 0.0}));
  rig.exec.step();
  const sim::AgentPose before = rig.stage->pose();
  rig.send(ActionKind::kVelocity, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.5);
  rig.send(ActionKind::kVelocity, 100.0, 0.0, 0.5);  // beyond max speed
  rig.send(ActionKind::kVelocity, 0.5, 0.0, 5.0);    // duration above 1 s
  rig.send(ActionKind::kVelocity, 0.5, 0.0, 0.0);    // no duration
  rig.send(static_cast<ActionKind>(99));
  for (int i = 0; i < 5; ++i) rig.exec.step();
  EXPECT_EQ(rig.stage->rejectedActions(), 5u);
  EXPECT_EQ(rig.stage->health().snapshot().rejected, 5u);
  EXPECT_EQ(rig.stage->actionsApplied(), 0u);
  EXPECT_EQ(rig.stage->pose().x_m, before.x_m);
  EXPECT_EQ(rig.stage->pose().y_m, before.y_m);
  EXPECT_EQ(rig.stage->pose().yaw_rad, before.yaw_rad);
  EXPECT_EQ(rig.stage->framesPublished(), 6u);  // still rendering every tick
}

TEST(SimStage, EpisodeGoesToGroundTruthAndResetRestoresTheStart) {
  SimRig rig(roomStage({3.0, 0.8, 0.0}));
  sim::Episode ep;
  ep.id = 42;
  ep.start = {2.5, 3.2, -M_PI / 2};
  sim::EpisodeTarget t;
  t.instruction = "find the remote on the table";
  t.kind = sim::InstructionKind::kRelation;
  t.instance_id = 6;
  ep.targets.push_back(t);
  ASSERT_TRUE(rig.stage->setEpisode(ep).isOk());
  rig.send(ActionKind::kMoveForward);  // discarded by the reset of the next tick
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pose().x_m, 2.5, 1e-12);
  EXPECT_NEAR(rig.stage->pose().y_m, 3.2, 1e-12);
  auto gt = rig.truth.take();
  ASSERT_TRUE(gt);
  EXPECT_EQ(gt->episode_id, 42u);
  ASSERT_EQ(gt->targets.size(), 1u);
  EXPECT_EQ(gt->targets[0].instance_id, 6u);
  EXPECT_EQ(gt->targets[0].kind, "relation");
  EXPECT_NEAR(gt->targets[0].position_W[0], 1.5, 1e-9);
  EXPECT_NEAR(gt->targets[0].position_W[1], 2.0, 1e-9);
  EXPECT_EQ(gt->path_length_m, 0.0);

  rig.send(ActionKind::kMoveForward);
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pathLength(), 0.25, 1e-9);
  ASSERT_TRUE(rig.stage->resetAgent().isOk());
  rig.exec.step();
  EXPECT_NEAR(rig.stage->pose().y_m, 3.2, 1e-12);
  EXPECT_EQ(rig.stage->pathLength(), 0.0);

  // Bad requests change nothing.
  sim::Episode bad = ep;
  bad.targets[0].instance_id = 999;
  EXPECT_FALSE(rig.stage->setEpisode(bad).isOk());
  EXPECT_FALSE(rig.stage->resetAgent(sim::AgentPose{1.5, 2.0, 0.0}).isOk());   // inside the table
  EXPECT_FALSE(rig.stage->resetAgent(sim::AgentPose{-5.0, 2.0, 0.0}).isOk());  // outside
}

TEST(SimStage, GeneratedSceneWithoutEpisodeStartsFree) {
  SimStageConfig c = smallCamera();
  c.scene.seed = 3;
  c.generate_episode = false;
  auto s = SimStage::create("sim", c);
  ASSERT_TRUE(s.hasValue()) << s.status().toString();
  EXPECT_FALSE((*s)->episode().has_value());
  EXPECT_TRUE((*s)->agent().isFree((*s)->pose().x_m, (*s)->pose().y_m));
}

TEST(SimStage, BadConfigIsAnError) {
  SimStageConfig c = smallCamera();
  c.actions_per_tick = 0;
  EXPECT_FALSE(SimStage::create("sim", c, testing::makeTwoRemotesRoom()).hasValue());
  c = smallCamera();
  c.generate_episode = false;
  c.start_pose = sim::AgentPose{1.5, 2.0, 0.0};  // inside the table
  EXPECT_FALSE(SimStage::create("sim", c, testing::makeTwoRemotesRoom()).hasValue());
  c.start_pose.reset();
  c.scene.scene_path = "/nonexistent/scene.json";
  EXPECT_FALSE(SimStage::create("sim", c).hasValue());
}

}  // namespace
}  // namespace divnav::graph

// The registry factories of the sim / perception / language stages, wired together in lockstep.
namespace divnav::graph {
namespace {

using namespace dataflow;

TEST(IoStageFactories, BuildAWorkingSimGraphFromYaml) {
  StageRegistry reg;
  ASSERT_TRUE(registerSimStages(reg).isOk());
  ASSERT_TRUE(registerLanguageStages(reg).isOk());
  const char* common = "scene_seed: 5, ";
  auto sim = reg.create("sim", YAML::Load(std::string("{") + common +
                                          "width_px: 96, height_px: 96, episode_index: 0, "
                                          "depth_noise_std_per_m: 0.01, period_ms: 100}"));
  ASSERT_TRUE(sim.hasValue()) << sim.status().toString();
  EXPECT_EQ((*sim)->schedule().period_ns, 100'000'000);
  auto encode = reg.create("encode", YAML::Load(std::string("{") + common + "patch_noise: 0.1}"));
  ASSERT_TRUE(encode.hasValue()) << encode.status().toString();
  auto detect = reg.create("detect", YAML::Load(std::string("{") + common + "expected_dim: 768}"));
  ASSERT_TRUE(detect.hasValue()) << detect.status().toString();
  auto decompose =
      reg.create("decompose", YAML::Load(std::string("{") + common + "synchronous: true}"));
  ASSERT_TRUE(decompose.hasValue()) << decompose.status().toString();
  auto validate = reg.create("validate", YAML::Load(std::string("{") + common +
                                                    "synchronous: true, false_reject_rate: 0}"));
  ASSERT_TRUE(validate.hasValue()) << validate.status().toString();
  // The scene-backed stages of one process share one scene.
  auto* s = dynamic_cast<SimStage*>(sim->get());
  ASSERT_NE(s, nullptr);
  EXPECT_GE(s->sharedScene().use_count(), 5);

  Bus bus;
  std::vector<dataflow::Stage*> stages = {sim->get(), encode->get(), decompose->get(),
                                          detect->get(), validate->get()};
  for (auto* st : stages) ASSERT_TRUE(st->connect(bus).isOk()) << st->name();
  auto instr =
      *bus.advertise<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind, "test");
  auto patches = *bus.subscribe<PatchEmbeddingsMsg>(
      topics::kPatchEmbeddings.name, topics::kPatchEmbeddings.kind, Delivery::kLatest);
  auto dets = *bus.subscribe<DetectionsMsg>(topics::kDetections.name, topics::kDetections.kind,
                                            Delivery::kLatest);
  bus.freeze();
  runtime::SimulatedClock clock;
  LockstepExecutor exec(clock, 100'000'000);
  for (auto* st : stages) exec.add(*st);
  ASSERT_TRUE(exec.start().isOk());
  {
    Loan<InstructionMsg> m = instr.loan();
    ASSERT_TRUE(m);
    m->query_id = 1;
    m->text = "find the sofa";
    instr.publish(std::move(m));
  }
  exec.step();
  exec.step();
  auto p = patches.take();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->header.source_seq, 2u);
  auto d = dets.take();
  ASSERT_TRUE(d);
  EXPECT_EQ(d->query_id, 1u);
  exec.stop();
  for (auto* st : stages) EXPECT_EQ(st->health().snapshot().rejected, 0u) << st->name();
}

TEST(IoStageFactories, BadKeysAndValuesAreErrors) {
  StageRegistry reg;
  ASSERT_TRUE(registerSimStages(reg).isOk());
  ASSERT_TRUE(registerLanguageStages(reg).isOk());
  EXPECT_FALSE(reg.create("sim", YAML::Load("{scene_seed: 5, colour: red}")).hasValue());
  EXPECT_FALSE(reg.create("sim", YAML::Load("{scene_seed: 5, start_x_m: 1.0}")).hasValue());
  EXPECT_FALSE(reg.create("sim", YAML::Load("{scene_seed: -1}")).hasValue());
  EXPECT_FALSE(reg.create("sim", YAML::Load("{scene_path: /nonexistent.json}")).hasValue());
  EXPECT_FALSE(reg.create("detect", YAML::Load("{max_recall: 2}")).hasValue());
  EXPECT_FALSE(reg.create("decompose", YAML::Load("{backend: oracle}")).hasValue());
  EXPECT_FALSE(reg.create("validate", YAML::Load("{backend: sim, timeout_s: -1}")).hasValue());
  EXPECT_FALSE(reg.create("encode", YAML::Load("{grid_rows: 0}")).hasValue());
  auto v = reg.create("validate", YAML::Load("{backend: lvlm, lvlm_url: 'http://127.0.0.1:9/v1'}"));
  EXPECT_TRUE(v.hasValue()) << v.status().toString();
}

}  // namespace
}  // namespace divnav::graph

// Real threads: the sim stage and an asynchronous decompose stage on StageThreads (steady clock,
// 10 ms period) while the test thread calls the control API and reads the topics through its own
// subscriptions. Checks only outcomes (no timing); also the case the TSan build exercises.
namespace divnav::graph {
namespace {

using namespace dataflow;

TEST(IoStagesThreaded, ControlApiAndAsyncDecomposeUnderStageThreads) {
  SimStageConfig c = smallCamera();
  c.generate_episode = false;
  c.start_pose = sim::AgentPose{3.0, 0.8, 0.0};
  const auto scene = testing::makeTwoRemotesRoom();
  auto sim_stage = std::move(*SimStage::create("sim", c, scene));
  auto dec = makeSimDecomposeStage("decompose", DecomposeStageConfig{}, scene, {});
  ASSERT_TRUE(dec.hasValue());
  runtime::SchedulerConfig sched;
  sched.period_ns = 10'000'000;
  sim_stage->setSchedule(sched);
  (*dec)->setSchedule(sched);
  Bus bus;
  ASSERT_TRUE(sim_stage->connect(bus).isOk());
  ASSERT_TRUE((*dec)->connect(bus).isOk());
  auto instr =
      *bus.advertise<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind, "test");
  auto qs = *bus.subscribe<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind,
                                        Delivery::kLatest);
  auto gt = *bus.subscribe<GroundTruthMsg>(topics::kGroundTruth.name, topics::kGroundTruth.kind,
                                           Delivery::kLatest);
  bus.freeze();
  ASSERT_TRUE(sim_stage->start().isOk());
  ASSERT_TRUE((*dec)->start().isOk());
  runtime::SteadyClock clock;
  {
    StageThread t1(*sim_stage, clock);
    StageThread t2(**dec, clock);
    if (auto m = instr.loan()) {
      m->query_id = 1;
      m->text = "find the remote on the table";
      instr.publish(std::move(m));
    }
    ASSERT_TRUE(sim_stage->resetAgent(sim::AgentPose{2.5, 3.2, 0.0}).isOk());
    bool got_query = false;
    bool moved = false;
    for (int i = 0; i < 5000 && !(got_query && moved); ++i) {
      if (auto q = qs.take()) got_query = q->query_id == 1 && q->texts.front() == "remote";
      if (auto g = gt.take()) moved = std::abs(g->agent_y_m - 3.2) < 1e-9;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    EXPECT_TRUE(got_query);
    EXPECT_TRUE(moved);
    t1.stopAndJoin();
    t2.stopAndJoin();
  }
  EXPECT_GT(sim_stage->framesPublished(), 0u);
  EXPECT_EQ((*dec)->published(), 1u);
}

}  // namespace
}  // namespace divnav::graph
