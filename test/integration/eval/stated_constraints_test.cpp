// SIMULATION ONLY. Issue 10, defects 1 and 2, through every stage (sim, decompose, validate,
// encode, detect, integrate, update, query, blend, select, mission) in lockstep:
// - "find the cup" with the cup in a bedroom: the rules infer "in the kitchen" (Q = {cup,
//   kitchen}); that place steers the search only, so the cup is validated and FOUND (it used to be
//   rejected by the validator, which checked the inferred place as a constraint);
// - the OneMap baseline queries the map with the primary target alone (Q = {cup}; it used to
//   re-send "cup" through the decomposer, which added the kitchen again).
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "divnav/eval/episode_runner.hpp"
#include "sim_test_scenes.hpp"
#include "small_room_run.hpp"

namespace divnav::eval {
namespace {

using sim::testing::addBox;

struct Bedroom {
  std::shared_ptr<const sim::Scene> scene;
  std::uint32_t cup = 0;
};

// The 6 x 4 m test room as a bedroom: a nightstand at the east end with a cup near its south
// edge (reachable within 0.5 m). No kitchen anywhere.
Bedroom makeBedroom() {
  sim::Scene s = sim::testing::makeEmptyRoom();
  s.rooms[0].type = sim::RoomType::kBedroom;
  const auto stand =
      addBox(s, "nightstand", sim::InstanceKind::kFurniture, {4.5, 1.0, 0.0}, {5.0, 1.5, 0.55});
  Bedroom b;
  b.cup = addBox(s, "cup", sim::InstanceKind::kObject, {4.7, 1.02, 0.55}, {4.8, 1.11, 0.66});
  s.instances[b.cup - 1].relations.push_back({sim::RelationType::kOn, stand, -1});
  s.instances[b.cup - 1].relations.push_back({sim::RelationType::kIn, 0, 0});
  b.scene = std::make_shared<const sim::Scene>(std::move(s));
  return b;
}

sim::Episode findTheCup(const Bedroom& b) {
  sim::Episode ep;
  ep.start = {1.5, 2.0, 0.0};  // facing east, the nightstand 3 m ahead
  sim::EpisodeTarget t;
  t.instruction = "find the cup";
  t.kind = sim::InstructionKind::kSimple;
  t.instance_id = b.cup;
  t.category = "cup";
  ep.targets = {t};
  return ep;
}

TEST(StatedConstraints, CupInTheBedroomIsValidatedAndFound) {
  const Bedroom b = makeBedroom();
  constexpr int kSeeds = 4;
  int found = 0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    EpisodeTrace trace;
    auto r = runEpisode(b.scene, findTheCup(b),
                        testing::smallRoomRun(graph::MissionMethod::kDivNav, seed, 200), &trace);
    ASSERT_TRUE(r.hasValue()) << r.status().toString();
    const TargetResult& t = r->targets.at(0);
    std::printf("noise seed %d: %s after %d steps, %d validations, %d rejections (%s)\n",
                static_cast<int>(seed), targetOutcomeName(t.outcome), t.steps, t.validations,
                t.rejections, t.termination.c_str());
    // The inferred place is in Q (it steers the search), so this run exercises the defect.
    EXPECT_EQ(trace.targets.at(0).query_texts, (std::vector<std::string>{"cup", "kitchen"}));
    EXPECT_NE(t.outcome, TargetOutcome::kFalsePositive);
    if (t.outcome == TargetOutcome::kSuccess) {
      ++found;
      EXPECT_GE(t.validations, 1);  // FOUND came from a confirmed validation
      EXPECT_EQ(t.rejections, 0);   // and the first validation of the cup confirmed it
    }
  }
  EXPECT_GE(found, kSeeds - 1);
}

TEST(OneMapBaseline, QueriesTheMapWithThePrimaryTargetAlone) {
  const Bedroom b = makeBedroom();
  for (const auto method : {graph::MissionMethod::kOneMap, graph::MissionMethod::kDivNav}) {
    EpisodeTrace trace;
    auto r = runEpisode(b.scene, findTheCup(b), testing::smallRoomRun(method, 1, 60), &trace);
    ASSERT_TRUE(r.hasValue()) << r.status().toString();
    const auto& t = trace.targets.at(0);
    const std::size_t cells = 128 * 128;
    if (method == graph::MissionMethod::kOneMap) {
      EXPECT_EQ(t.query_texts, std::vector<std::string>{"cup"});
      EXPECT_EQ(r->targets.at(0).query_set, std::vector<std::string>{"cup"});
      EXPECT_EQ(t.s_i.size(), cells);  // the query stage holds one similarity map
      EXPECT_EQ(r->targets.at(0).validations, 0);
    } else {
      EXPECT_EQ(t.query_texts, (std::vector<std::string>{"cup", "kitchen"}));
      EXPECT_EQ(t.s_i.size(), 2 * cells);
    }
  }
}

}  // namespace
}  // namespace divnav::eval
