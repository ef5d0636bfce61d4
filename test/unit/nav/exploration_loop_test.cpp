// Closed loops without the simulator (nav_test_world.hpp): frontier exploration of a four-room
// house, and a full mission where two objects of the target class exist and only one satisfies
// the instruction. Checks that the pieces work together (reachable goals, no endless loops,
// consensus gate, validation, rejection and blacklisting).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/consensus_filter.hpp"
#include "divnav/nav/frontier_extractor.hpp"
#include "divnav/nav/goal_selector.hpp"
#include "divnav/nav/mission_state_machine.hpp"
#include "divnav/nav/path_follower.hpp"
#include "nav_test_world.hpp"

namespace divnav::nav {
namespace {

using testing::FakeHouse;

/// Plans to (x, y) and returns the follower's action; nullopt if there is no path.
struct Mover {
  AStarPlanner planner;
  PathFollower follower;
  Path path;
  std::vector<Waypoint> waypoints;
  explicit Mover(FollowerConfig cfg = {}) : follower(cfg) {}
  std::optional<FollowerAction> toward(FakeHouse& house, double x, double y) {
    const auto& m = house.map;
    EXPECT_TRUE(planner.setMap(m.grid, m.layers.navigable, m.layers.occupied).isOk());
    if (!planner.planWorld(house.pose.x_m, house.pose.y_m, x, y, path).ok()) return std::nullopt;
    pathToWaypoints(m.grid, path, waypoints);
    EXPECT_TRUE(follower.setPath(waypoints).isOk());
    auto a = follower.nextAction(house.pose);
    EXPECT_TRUE(a.hasValue());
    return a.hasValue() ? std::optional(*a) : std::nullopt;
  }
};

TEST(ExplorationLoop, FrontierExplorationCoversAFourRoomHouse) {
  FakeHouse house;
  const GridGeometry& g = house.map.grid;
  FrontierExtractor frontiers;
  GoalSelector selector;
  Mover mover;
  std::vector<NavCandidate> candidates;
  int steps = 0, goals = 0;
  bool done = false;
  for (; steps < 3000 && !done; ++steps) {
    house.sense();
    ASSERT_TRUE(frontiers.extract(g, house.map.layers, house.map.s_comb, candidates).isOk());
    auto decision = selector.select(candidates, house.pose);
    ASSERT_TRUE(decision.hasValue());
    if (!decision->goal) {
      done = true;
      break;
    }
    if (decision->change == GoalChange::kNew) ++goals;
    const auto a = mover.toward(house, decision->goal->x_m, decision->goal->y_m);
    if (!a) {
      ASSERT_TRUE(selector.blacklist(decision->goal->x_m, decision->goal->y_m).isOk());
      continue;
    }
    house.act(*a);
  }
  EXPECT_TRUE(done) << "no end after " << steps << " steps";
  const double fraction = house.exploredFraction();
  EXPECT_GT(fraction, 0.9) << goals << " goals";
  for (auto [x, y] : {std::pair{20, 20}, {60, 20}, {20, 60}, {60, 60}})
    EXPECT_EQ(house.map.layers.explored[y * FakeHouse::kN + x], 1) << x << "," << y;
  std::printf("exploration: %d steps, %d goals, %.1f %% of the free cells explored\n", steps, goals,
              100.0 * fraction);
}

/// Synthetic S_comb of "the chair next to the table": high around the right chair (both terms of
/// the intersection), medium around the other chair (the max term only), low elsewhere.
float trueScore(const GridGeometry& g, int ix, int iy, Waypoint right, Waypoint other) {
  const double x = g.centerX(ix), y = g.centerY(iy);
  const double dr = std::hypot(x - right.x_m, y - right.y_m);
  const double dw = std::hypot(x - other.x_m, y - other.y_m);
  return static_cast<float>(0.1 + 0.5 * std::exp(-dr * dr / 0.5) + 0.3 * std::exp(-dw * dw / 0.5));
}

TEST(ExplorationLoop, MissionFindsTheRightOneOfTwoSameClassObjects) {
  FakeHouse house;
  const GridGeometry& g = house.map.grid;
  // The wrong chair is in the room next to the start, the right one in the far room.
  const Waypoint other{g.centerX(60), g.centerY(20)};
  const Waypoint right{g.centerX(60), g.centerY(60)};
  FrontierExtractor frontiers;
  GoalSelector selector;
  ConsensusFilter consensus(5.0, static_cast<std::size_t>(g.cellCount()));
  FollowerConfig fcfg;
  fcfg.goal_tolerance_m = 0.3;  // The mission validates within 0.5 m.
  Mover mover(fcfg);
  MissionConfig mcfg;
  mcfg.step_budget = 3000;
  MissionStateMachine mission(mcfg);
  ASSERT_TRUE(mission.begin(1).isOk());
  std::vector<NavCandidate> candidates;
  std::vector<MapDetection> detections;
  std::optional<ValidationVerdict> pending;
  std::optional<Waypoint> found;
  int validations = 0, rejections = 0, gated = 0, steps = 0;
  for (; steps < 4000; ++steps) {
    house.sense();
    auto& m = house.map;
    for (int iy = 0; iy < FakeHouse::kN; ++iy)
      for (int ix = 0; ix < FakeHouse::kN; ++ix)
        if (m.layers.observed[iy * FakeHouse::kN + ix])
          m.setS(ix, iy, trueScore(g, ix, iy, right, other));
    ASSERT_TRUE(consensus.update(m.s_comb, m.layers.observed).isOk());
    ASSERT_TRUE(frontiers.extract(g, m.layers, m.s_comb, candidates).isOk());
    auto decision = selector.select(candidates, house.pose);
    ASSERT_TRUE(decision.hasValue());
    // The detector fires on either chair within 1.5 m.
    detections.clear();
    for (const Waypoint& chair : {other, right}) {
      if (std::hypot(chair.x_m - house.pose.x_m, chair.y_m - house.pose.y_m) > 1.5) continue;
      MapDetection d;
      d.cell = *g.cellAt(chair.x_m, chair.y_m);
      d.x_m = chair.x_m;
      d.y_m = chair.y_m;
      d.detector_score = 0.9f;
      d.s_comb = m.s(d.cell.ix, d.cell.iy);
      gated += passesConsensus(true, d.cell, g, m.s_comb, m.layers.observed, consensus.threshold())
                   ? 0
                   : 1;
      detections.push_back(d);
    }
    MissionInput in;
    in.pose = house.pose;
    in.candidate_count = decision->eligible_candidates;
    in.detections = detections;
    in.consensus_threshold = consensus.threshold();
    in.verdict = pending;
    pending.reset();
    auto out = mission.step(in);
    ASSERT_TRUE(out.hasValue());
    if (out->reset_checked) selector.reset();
    if (out->mark_searched) {
      ++rejections;
      ASSERT_TRUE(selector.blacklist(out->searched_place.x_m, out->searched_place.y_m, 1.0).isOk());
    }
    if (out->request_validation) {
      ++validations;
      // The validator sees the image at the target: only the right chair satisfies the relation.
      const bool ok = std::hypot(out->target.x_m - right.x_m, out->target.y_m - right.y_m) < 0.1;
      pending = ValidationVerdict{out->validation_request_id, ok};
    }
    if (out->call_found) {
      found = out->target;
      break;
    }
    if (out->state == MissionState::kTerminatedNotFound) break;
    if (out->state == MissionState::kValidating) continue;  // Wait for the validator.
    std::optional<Waypoint> goal;
    if (out->has_target)
      goal = out->target;
    else if (decision->goal)
      goal = Waypoint{decision->goal->x_m, decision->goal->y_m};
    if (!goal) continue;
    const auto a = mover.toward(house, goal->x_m, goal->y_m);
    if (a) house.act(*a);
  }
  ASSERT_TRUE(found) << "state " << missionStateName(mission.state()) << " after " << steps
                     << " steps, " << validations << " validations";
  EXPECT_NEAR(found->x_m, right.x_m, 1e-9);
  EXPECT_NEAR(found->y_m, right.y_m, 1e-9);
  EXPECT_EQ(validations, rejections + 1);
  std::printf(
      "mission: FOUND after %d steps, %d validations, %d rejections, %d detections gated out\n",
      steps, validations, rejections, gated);
}

}  // namespace
}  // namespace divnav::nav
