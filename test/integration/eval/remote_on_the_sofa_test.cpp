// SIMULATION ONLY. End to end through every stage (sim, decompose, validate, encode, detect,
// integrate, update, query, blend, select, mission) in lockstep: a room with a remote on a table
// (seen first) and a remote on a sofa. "find the remote on the sofa": DIV-Nav (Q = {remote, sofa},
// S_comb, validation) finds the remote on the sofa; the OneMap baseline (primary target only, no
// validation) calls FOUND on the remote on the table.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "divnav/eval/episode_runner.hpp"
#include "sim_test_scenes.hpp"
#include "small_room_run.hpp"

namespace divnav::eval {
namespace {

using sim::testing::addBox;

struct Room {
  std::shared_ptr<const sim::Scene> scene;
  std::uint32_t table_remote = 0;
  std::uint32_t sofa_remote = 0;
};

// 6 x 4 m living room; table [1, 2] x [1.5, 2.5], sofa [4, 5.5] x [1.5, 2.4]; each with a remote
// near its south edge (reachable within 0.5 m).
Room makeRoom() {
  sim::Scene s = sim::testing::makeEmptyRoom();
  const auto table =
      addBox(s, "table", sim::InstanceKind::kFurniture, {1.0, 1.5, 0.0}, {2.0, 2.5, 0.75});
  const auto sofa =
      addBox(s, "sofa", sim::InstanceKind::kFurniture, {4.0, 1.5, 0.0}, {5.5, 2.4, 0.45});
  Room room;
  room.table_remote =
      addBox(s, "remote", sim::InstanceKind::kObject, {1.4, 1.55, 0.75}, {1.6, 1.7, 0.78});
  room.sofa_remote =
      addBox(s, "remote", sim::InstanceKind::kObject, {4.6, 1.55, 0.45}, {4.8, 1.7, 0.48});
  s.instances[room.table_remote - 1].relations.push_back({sim::RelationType::kOn, table, -1});
  s.instances[room.sofa_remote - 1].relations.push_back({sim::RelationType::kOn, sofa, -1});
  room.scene = std::make_shared<const sim::Scene>(std::move(s));
  return room;
}

EpisodeResult run(graph::MissionMethod method, const Room& room, std::uint64_t noise_seed) {
  sim::Episode ep;
  ep.start = {1.5, 0.5, 1.5708};  // facing the table (and its remote)
  sim::EpisodeTarget target;
  target.instruction = "find the remote on the sofa";
  target.kind = sim::InstructionKind::kRelation;
  target.instance_id = room.sofa_remote;
  target.category = "remote";
  target.relation = "on";
  target.reference = "sofa";
  target.ambiguous_category = true;
  ep.targets = {target};
  auto r = runEpisode(room.scene, ep, testing::smallRoomRun(method, noise_seed, 150));
  EXPECT_TRUE(r.hasValue()) << r.status().toString();
  return r ? *r : EpisodeResult{};
}

// The detector is noisy (recall falls with distance), so one run can miss the far remote by bad
// luck: the claim is checked over several noise seeds, with a required majority.
TEST(RemoteOnTheSofa, DivNavFindsItTheBaselineCallsFoundOnTheOtherRemote) {
  const Room room = makeRoom();
  constexpr int kSeeds = 6;
  int divnav_found = 0, onemap_wrong = 0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const EpisodeResult divnav = run(graph::MissionMethod::kDivNav, room, seed);
    const EpisodeResult onemap = run(graph::MissionMethod::kOneMap, room, seed);
    ASSERT_EQ(divnav.targets.size(), 1u);
    ASSERT_EQ(onemap.targets.size(), 1u);
    const TargetResult& d = divnav.targets[0];
    const TargetResult& o = onemap.targets[0];
    std::printf("noise seed %d: divnav %s (%d steps, %d validations, %s), onemap %s (%d steps)\n",
                static_cast<int>(seed), targetOutcomeName(d.outcome), d.steps, d.validations,
                d.termination.c_str(), targetOutcomeName(o.outcome), o.steps);
    divnav_found += d.outcome == TargetOutcome::kSuccess;
    onemap_wrong += o.outcome == TargetOutcome::kFalsePositive;
    EXPECT_NE(d.outcome, TargetOutcome::kFalsePositive) << "seed " << seed;  // validated
    EXPECT_EQ(o.validations, 0);  // the baseline does not validate
  }
  EXPECT_GE(divnav_found, kSeeds - 1);
  EXPECT_GE(onemap_wrong, kSeeds - 1);
}

}  // namespace
}  // namespace divnav::eval
