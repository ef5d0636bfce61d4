// A closed exploration loop without the simulator: a fake sensor reveals the map around the
// agent, and frontier extraction, goal selection, A* and the discrete path follower must explore
// a house of four rooms. Checks that the pieces work together (reachable goals, no endless loops).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/frontier_extractor.hpp"
#include "divnav/nav/goal_selector.hpp"
#include "divnav/nav/path_follower.hpp"
#include "nav_test_grids.hpp"

namespace divnav::nav {
namespace {

constexpr int kN = 80;  // 8 m x 8 m at 0.1 m.

struct World {
  std::vector<std::uint8_t> wall;  // Ground truth.
  bool blocked(int ix, int iy) const {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = ix + dx, y = iy + dy;
        if (x < 0 || y < 0 || x >= kN || y >= kN || wall[y * kN + x]) return true;
      }
    return false;
  }
};

World fourRooms() {
  World w;
  w.wall.assign(kN * kN, 0);
  for (int t = 0; t < kN; ++t) {
    w.wall[t] = w.wall[(kN - 1) * kN + t] = w.wall[t * kN] = w.wall[t * kN + kN - 1] = 1;
    // Inner walls at 40 with a 1 m door in each half.
    if (!(t >= 15 && t < 25) && !(t >= 55 && t < 65)) {
      w.wall[40 * kN + t] = 1;
      w.wall[t * kN + 40] = 1;
    }
  }
  return w;
}

TEST(ExplorationLoop, FrontierExplorationCoversAFourRoomHouse) {
  const World world = fourRooms();
  testing::TestMap m = testing::blankMap(kN, kN);
  const GridGeometry& g = m.grid;
  FrontierExtractor frontiers;
  GoalSelector selector;
  AStarPlanner planner;
  PathFollower follower;
  std::vector<NavCandidate> candidates;
  Path path;
  std::vector<Waypoint> waypoints;
  Pose2D pose{g.centerX(20), g.centerY(20), 0.0};

  auto sense = [&] {
    const auto c = g.cellAt(pose.x_m, pose.y_m);
    for (int iy = 0; iy < kN; ++iy)
      for (int ix = 0; ix < kN; ++ix) {
        const double r = std::hypot(ix - c->ix, iy - c->iy) * g.cell_size_m;
        if (r > 1.5) continue;
        const std::size_t i = static_cast<std::size_t>(iy) * kN + ix;
        m.layers.observed[i] = 1;
        if (r <= 1.0) m.layers.explored[i] = 1;
        m.layers.occupied[i] = world.wall[i];
      }
    for (int iy = 0; iy < kN; ++iy)
      for (int ix = 0; ix < kN; ++ix) {
        bool free = true;
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int x = ix + dx, y = iy + dy;
            free = !(x >= 0 && y >= 0 && x < kN && y < kN && m.layers.occupied[y * kN + x]);
          }
        m.layers.navigable[static_cast<std::size_t>(iy) * kN + ix] = free;
      }
  };

  int steps = 0, goals = 0;
  bool done = false;
  for (; steps < 3000 && !done; ++steps) {
    sense();
    ASSERT_TRUE(frontiers.extract(g, m.layers, m.s_comb, candidates).isOk());
    auto decision = selector.select(candidates, pose);
    ASSERT_TRUE(decision.hasValue());
    if (!decision->goal) {
      done = true;
      break;
    }
    if (decision->change == GoalChange::kNew) ++goals;
    ASSERT_TRUE(planner.setMap(g, m.layers.navigable, m.layers.occupied).isOk());
    const auto r =
        planner.planWorld(pose.x_m, pose.y_m, decision->goal->x_m, decision->goal->y_m, path);
    if (!r.ok()) {
      ASSERT_TRUE(selector.blacklist(decision->goal->x_m, decision->goal->y_m).isOk());
      continue;
    }
    pathToWaypoints(g, path, waypoints);
    ASSERT_TRUE(follower.setPath(waypoints).isOk());
    auto action = follower.nextAction(pose);
    ASSERT_TRUE(action.hasValue());
    switch (*action) {
      case FollowerAction::kTurnLeft:
        pose.yaw_rad += 15.0 * std::numbers::pi / 180.0;
        break;
      case FollowerAction::kTurnRight:
        pose.yaw_rad -= 15.0 * std::numbers::pi / 180.0;
        break;
      case FollowerAction::kStop:
        break;
      case FollowerAction::kForward: {
        // Move in 1 cm substeps, stop before a blocked cell (truth, agent radius 1 cell).
        for (int k = 0; k < 25; ++k) {
          const double x = pose.x_m + 0.01 * std::cos(pose.yaw_rad);
          const double y = pose.y_m + 0.01 * std::sin(pose.yaw_rad);
          const auto c = g.cellAt(x, y);
          if (!c || world.blocked(c->ix, c->iy)) break;
          pose.x_m = x;
          pose.y_m = y;
        }
        break;
      }
    }
  }
  // Coverage of the free space (cells not blocked for the agent).
  int free = 0, explored = 0;
  for (int iy = 0; iy < kN; ++iy)
    for (int ix = 0; ix < kN; ++ix) {
      if (world.wall[iy * kN + ix]) continue;
      ++free;
      explored += m.layers.explored[iy * kN + ix];
    }
  EXPECT_TRUE(done) << "no end after " << steps << " steps";
  EXPECT_GT(static_cast<double>(explored) / free, 0.9)
      << explored << " of " << free << " free cells explored, " << goals << " goals";
  // All four rooms visited: each room centre explored.
  for (auto [x, y] : {std::pair{20, 20}, {60, 20}, {20, 60}, {60, 60}})
    EXPECT_EQ(m.layers.explored[y * kN + x], 1) << x << "," << y;
  RecordProperty("steps", steps);
  RecordProperty("goals", goals);
  std::printf("exploration: %d steps, %d goals, %d/%d free cells explored\n", steps, goals,
              explored, free);
}

}  // namespace
}  // namespace divnav::nav
