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
#include "divnav/nav/cluster_extractor.hpp"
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
  explicit Mover(FollowerConfig cfg = {}) { EXPECT_TRUE(follower.setConfig(cfg).isOk()); }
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

/// Synthetic S_comb of an instruction: high around the object that satisfies it (both terms of
/// the intersection), medium around a same-class distractor (the max term only), low elsewhere.
float trueScore(const GridGeometry& g, int ix, int iy, Waypoint right,
                std::optional<Waypoint> other) {
  const double x = g.centerX(ix), y = g.centerY(iy);
  const double dr = std::hypot(x - right.x_m, y - right.y_m);
  double s = 0.1 + 0.5 * std::exp(-dr * dr / 0.5);
  if (other) {
    const double dw = std::hypot(x - other->x_m, y - other->y_m);
    s += 0.3 * std::exp(-dw * dw / 0.5);
  }
  return static_cast<float>(s);
}

struct QueryRun {
  std::optional<Waypoint> found;
  int steps = 0;
  int validations = 0;
  int rejections = 0;
  std::optional<CandidateSource> first_goal_source;
};

/// Runs the mission's current query in the fake house: sense, S_comb, consensus, frontiers and
/// clusters, selection, mission step, fake detector (fires within 1.5 m of a target-class
/// object) and fake validator (confirms only `right`), planning and following.
QueryRun runQuery(FakeHouse& house, MissionStateMachine& mission, GoalSelector& selector,
                  Waypoint right, std::optional<Waypoint> other) {
  const GridGeometry& g = house.map.grid;
  FrontierExtractor frontiers;
  ClusterExtractor clusters;
  ConsensusFilter consensus(5.0, static_cast<std::size_t>(g.cellCount()));
  FollowerConfig fcfg;
  fcfg.goal_tolerance_m = 0.3;  // The mission validates within 0.5 m.
  Mover mover(fcfg);
  std::vector<NavCandidate> f, c, all;
  std::vector<MapDetection> detections;
  std::optional<ValidationVerdict> pending;
  QueryRun run;
  auto& m = house.map;
  for (; run.steps < 4000; ++run.steps) {
    if (mission.resetPending()) {  // A new query: C and the selector start empty.
      house.resetChecked();
      selector.reset();
    }
    house.sense();
    for (int iy = 0; iy < FakeHouse::kN; ++iy)
      for (int ix = 0; ix < FakeHouse::kN; ++ix)
        m.setS(
            ix, iy,
            m.layers.observed[iy * FakeHouse::kN + ix] ? trueScore(g, ix, iy, right, other) : 0.0f);
    EXPECT_TRUE(consensus.update(m.s_comb, m.layers.observed).isOk());
    EXPECT_TRUE(frontiers.extract(g, m.layers, m.s_comb, f).isOk());
    EXPECT_TRUE(clusters.extract(g, m.layers, m.s_comb, c).isOk());
    all = f;
    all.insert(all.end(), c.begin(), c.end());
    auto decision = selector.select(all, house.pose);
    EXPECT_TRUE(decision.hasValue());
    if (!decision.hasValue()) break;
    if (!run.first_goal_source && decision->goal) run.first_goal_source = decision->goal->source;
    detections.clear();
    for (const std::optional<Waypoint>& object : {std::optional(right), other}) {
      if (!object || std::hypot(object->x_m - house.pose.x_m, object->y_m - house.pose.y_m) > 1.5)
        continue;
      MapDetection d;
      d.cell = *g.cellAt(object->x_m, object->y_m);
      d.x_m = object->x_m;
      d.y_m = object->y_m;
      d.detector_score = 0.9f;
      d.s_comb = m.s(d.cell.ix, d.cell.iy);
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
    EXPECT_TRUE(out.hasValue());
    if (!out.hasValue()) break;
    EXPECT_EQ(out->reset_checked, run.steps == 0);
    if (out->mark_searched) {
      ++run.rejections;
      EXPECT_TRUE(selector.blacklist(out->searched_place.x_m, out->searched_place.y_m, 1.0).isOk());
    }
    if (out->request_validation) {
      ++run.validations;
      const bool ok = std::hypot(out->target.x_m - right.x_m, out->target.y_m - right.y_m) < 0.1;
      pending = ValidationVerdict{out->validation_request_id, ok};
    }
    if (out->call_found) {
      run.found = out->target;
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
  return run;
}

TEST(ExplorationLoop, MissionFindsTheRightOneOfTwoSameClassObjects) {
  FakeHouse house;
  const GridGeometry& g = house.map.grid;
  // "The chair next to the table": the other chair is in the room next to the start, the right
  // one in the far room.
  const Waypoint other{g.centerX(60), g.centerY(20)};
  const Waypoint right{g.centerX(60), g.centerY(60)};
  MissionConfig mcfg;
  mcfg.step_budget = 3000;
  MissionStateMachine mission(mcfg);
  GoalSelector selector;
  ASSERT_TRUE(mission.begin(1).isOk());
  const QueryRun run = runQuery(house, mission, selector, right, other);
  ASSERT_TRUE(run.found) << "state " << missionStateName(mission.state()) << " after " << run.steps
                         << " steps, " << run.validations << " validations";
  EXPECT_NEAR(run.found->x_m, right.x_m, 1e-9);
  EXPECT_NEAR(run.found->y_m, right.y_m, 1e-9);
  EXPECT_EQ(run.validations, run.rejections + 1);
  std::printf("mission: FOUND after %d steps, %d validations, %d rejections\n", run.steps,
              run.validations, run.rejections);
}

TEST(ExplorationLoop, SecondQueryReachesAnAlreadyExploredObjectThroughACluster) {
  FakeHouse house;
  const GridGeometry& g = house.map.grid;
  const Waypoint chair{g.centerX(60), g.centerY(60)};
  const Waypoint plant{g.centerX(22), g.centerY(26)};  // Seen (and searched) early in query 0.
  MissionConfig mcfg;
  mcfg.step_budget = 3000;
  MissionStateMachine mission(mcfg);
  GoalSelector selector;
  ASSERT_TRUE(mission.begin(2).isOk());
  const QueryRun first = runQuery(house, mission, selector, chair, std::nullopt);
  ASSERT_TRUE(first.found);
  ASSERT_TRUE(mission.nextQuery().isOk());
  // The plant's cells are explored and, before the reset, searched: no cluster could point there.
  const auto plant_cell = *g.cellAt(plant.x_m, plant.y_m);
  EXPECT_EQ(house.map.layers.explored[g.linear(plant_cell)], 1);
  const QueryRun second = runQuery(house, mission, selector, plant, std::nullopt);
  ASSERT_TRUE(second.found) << missionStateName(mission.state());
  EXPECT_NEAR(second.found->x_m, plant.x_m, 1e-9);
  ASSERT_TRUE(second.first_goal_source);
  EXPECT_EQ(*second.first_goal_source, CandidateSource::kCluster);
  EXPECT_EQ(mission.queryIndex(), 1);
  std::printf("two queries: %d + %d steps\n", first.steps, second.steps);
}

}  // namespace
}  // namespace divnav::nav
