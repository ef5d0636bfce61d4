#include "divnav/nav/a_star_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <vector>

namespace divnav::nav {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

struct Grid {
  GridGeometry geometry;
  std::vector<std::uint8_t> navigable;
  std::vector<std::uint8_t> occupied;
};

Grid emptyGrid(int nx, int ny, double cell = 0.1) {
  Grid g;
  g.geometry.size_x = nx;
  g.geometry.size_y = ny;
  g.geometry.cell_size_m = cell;
  g.navigable.assign(static_cast<std::size_t>(nx) * ny, 1);
  g.occupied.assign(static_cast<std::size_t>(nx) * ny, 0);
  return g;
}

void block(Grid& g, int ix, int iy) {
  const auto i = static_cast<std::size_t>(iy) * g.geometry.size_x + ix;
  g.occupied[i] = 1;
  g.navigable[i] = 0;
}

Grid randomGrid(std::mt19937& rng, int nx, int ny, double density) {
  Grid g = emptyGrid(nx, ny);
  std::bernoulli_distribution occ(density);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      if (occ(rng)) block(g, ix, iy);
  // Some walls too, so paths must detour.
  std::uniform_int_distribution<int> x(0, nx - 1), y(0, ny - 1), len(3, 12);
  for (int w = 0; w < 4; ++w) {
    const int x0 = x(rng), y0 = y(rng), l = len(rng);
    const bool horizontal = w % 2 == 0;
    for (int k = 0; k < l; ++k) {
      const int ix = horizontal ? x0 + k : x0, iy = horizontal ? y0 : y0 + k;
      if (ix < nx && iy < ny) block(g, ix, iy);
    }
  }
  return g;
}

/// Reference: plain Dijkstra with the same step costs and move rules as the planner; the cost
/// from s to every cell (inf where unreachable), stopping early once t (-1: never) is settled.
std::vector<double> dijkstraAll(const AStarPlanner& planner, const Grid& g, CellIndex s, int ti,
                                bool corner_cutting) {
  const int nx = g.geometry.size_x, ny = g.geometry.size_y;
  const double cell = g.geometry.cell_size_m;
  std::vector<double> dist(g.navigable.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  const int si = s.iy * nx + s.ix;
  dist[si] = 0.0;
  q.push({0.0, si});
  while (!q.empty()) {
    auto [d, i] = q.top();
    q.pop();
    if (d > dist[i]) continue;
    if (i == ti) return dist;
    const int ix = i % nx, iy = i / nx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int jx = ix + dx, jy = iy + dy;
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const int j = jy * nx + jx;
        if (!g.navigable[j]) continue;
        const bool diag = dx && dy;
        if (diag && !corner_cutting && (!g.navigable[iy * nx + jx] || !g.navigable[jy * nx + ix]))
          continue;
        const double nd = d + (diag ? kSqrt2 : 1.0) * cell * planner.costMultiplier(j);
        if (nd < dist[j]) {
          dist[j] = nd;
          q.push({nd, j});
        }
      }
  }
  return dist;
}

double dijkstraCost(const AStarPlanner& planner, const Grid& g, CellIndex s, CellIndex t,
                    bool corner_cutting) {
  const int ti = t.iy * g.geometry.size_x + t.ix;
  return dijkstraAll(planner, g, s, ti, corner_cutting)[static_cast<std::size_t>(ti)];
}

/// Checks a path's connectivity, navigability, corner rule and recomputes its cost.
double checkPath(const AStarPlanner& planner, const Grid& g, const Path& p, bool corner_cutting) {
  const int nx = g.geometry.size_x;
  double cost = 0.0;
  for (std::size_t k = 0; k < p.cells.size(); ++k) {
    const CellIndex c = p.cells[k];
    EXPECT_TRUE(g.navigable[c.iy * nx + c.ix]) << "path through a blocked cell";
    if (k == 0) continue;
    const CellIndex b = p.cells[k - 1];
    const int dx = std::abs(c.ix - b.ix), dy = std::abs(c.iy - b.iy);
    EXPECT_TRUE(dx <= 1 && dy <= 1 && (dx || dy)) << "not 8-connected";
    if (dx && dy && !corner_cutting) {
      EXPECT_TRUE(g.navigable[b.iy * nx + c.ix] && g.navigable[c.iy * nx + b.ix]) << "corner cut";
    }
    cost += ((dx && dy) ? kSqrt2 : 1.0) * g.geometry.cell_size_m *
            planner.costMultiplier(c.iy * nx + c.ix);
  }
  return cost;
}

TEST(AStarPlanner, DistanceTransformIsExactEuclidean) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    Grid g = emptyGrid(37, 23, 0.1);
    std::bernoulli_distribution occ(0.03);
    std::vector<CellIndex> obstacles;
    for (int iy = 0; iy < 23; ++iy)
      for (int ix = 0; ix < 37; ++ix)
        if (occ(rng)) {
          block(g, ix, iy);
          obstacles.push_back({ix, iy});
        }
    ASSERT_FALSE(obstacles.empty());
    AStarPlanner planner;
    ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
    for (int iy = 0; iy < 23; ++iy)
      for (int ix = 0; ix < 37; ++ix) {
        double best = std::numeric_limits<double>::infinity();
        for (const auto& o : obstacles) best = std::min(best, std::hypot(ix - o.ix, iy - o.iy));
        EXPECT_NEAR(planner.obstacleDistanceM(iy * 37 + ix), best * 0.1, 1e-5) << ix << "," << iy;
      }
  }
  Grid free = emptyGrid(10, 10);
  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(free.geometry, free.navigable, free.occupied).isOk());
  EXPECT_TRUE(std::isinf(planner.obstacleDistanceM(55)));
  EXPECT_FLOAT_EQ(planner.costMultiplier(55), 1.0f);
}

TEST(AStarPlanner, CostMultiplierFollowsTheProximityFormula) {
  Grid g = emptyGrid(30, 5);
  block(g, 0, 2);
  PlannerConfig cfg;
  cfg.obstacle_influence_m = 1.0;
  cfg.obstacle_cost_weight = 4.0;
  AStarPlanner planner;
  ASSERT_TRUE(planner.setConfig(cfg).isOk());
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  for (int ix = 1; ix < 30; ++ix) {
    const double d = ix * 0.1;
    EXPECT_NEAR(planner.costMultiplier(2 * 30 + ix), 1.0 + 4.0 * std::max(0.0, 1.0 - d), 1e-5);
  }
}

TEST(AStarPlanner, StraightAndDiagonalPathsInFreeSpace) {
  Grid g = emptyGrid(50, 50);
  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  Path p;
  auto r = planner.plan({5, 5}, {25, 5}, p);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cost, 2.0, 1e-9);
  EXPECT_EQ(p.cells.size(), 21u);
  EXPECT_EQ(p.cells.front(), (CellIndex{5, 5}));
  EXPECT_EQ(p.cells.back(), (CellIndex{25, 5}));
  EXPECT_NEAR(p.length_m, 2.0, 1e-9);
  r = planner.plan({5, 5}, {15, 15}, p);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cost, 10 * kSqrt2 * 0.1, 1e-9);
  r = planner.plan({7, 7}, {7, 7}, p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(p.cells.size(), 1u);
  EXPECT_DOUBLE_EQ(r.cost, 0.0);
}

TEST(AStarPlanner, MatchesDijkstraOnRandomGrids) {
  int found = 0, not_found = 0;
  for (int seed = 0; seed < 300; ++seed) {
    std::mt19937 rng(1000 + seed);
    const double density = 0.05 + 0.3 * (seed % 7) / 6.0;
    Grid g = randomGrid(rng, 40, 30, density);
    PlannerConfig cfg;
    cfg.allow_corner_cutting = seed % 5 == 0;
    cfg.obstacle_cost_weight = (seed % 3) * 2.0;
    cfg.obstacle_influence_m = 0.2 + 0.1 * (seed % 4);
    cfg.snap_radius_m = 0.3;
    AStarPlanner planner;
    ASSERT_TRUE(planner.setConfig(cfg).isOk());
    ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
    std::uniform_int_distribution<int> x(0, 39), y(0, 29);
    for (int q = 0; q < 5; ++q) {
      Path p;
      const auto r = planner.plan({x(rng), y(rng)}, {x(rng), y(rng)}, p);
      if (r.error == PlanError::kStartOccupied || r.error == PlanError::kGoalOccupied) continue;
      const double ref = dijkstraCost(planner, g, r.start, r.goal, cfg.allow_corner_cutting);
      if (std::isinf(ref)) {
        EXPECT_EQ(r.error, PlanError::kNoPath) << "seed " << seed;
        EXPECT_TRUE(p.cells.empty());
        ++not_found;
        continue;
      }
      ASSERT_TRUE(r.ok()) << "seed " << seed << " " << planErrorName(r.error);
      EXPECT_NEAR(r.cost, ref, 1e-9 * std::max(1.0, ref)) << "seed " << seed;
      EXPECT_NEAR(checkPath(planner, g, p, cfg.allow_corner_cutting), r.cost, 1e-9);
      EXPECT_EQ(p.cells.front(), r.start);
      EXPECT_EQ(p.cells.back(), r.goal);
      ++found;
    }
  }
  // The sweep must exercise both outcomes.
  EXPECT_GT(found, 500);
  EXPECT_GT(not_found, 20);
}

TEST(AStarPlanner, PlanTowardsEndsAtTheReachableCellNearestAnUnreachableGoal) {
  int partial = 0, full = 0;
  for (int seed = 0; seed < 200; ++seed) {
    std::mt19937 rng(5000 + seed);
    const double density = 0.1 + 0.3 * (seed % 5) / 4.0;
    Grid g = randomGrid(rng, 36, 28, density);
    PlannerConfig cfg;
    cfg.allow_corner_cutting = seed % 4 == 0;
    cfg.obstacle_cost_weight = (seed % 3) * 2.0;
    cfg.snap_radius_m = 0.2;
    AStarPlanner planner;
    ASSERT_TRUE(planner.setConfig(cfg).isOk());
    ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
    std::uniform_int_distribution<int> x(0, 35), y(0, 27);
    for (int q = 0; q < 4; ++q) {
      const CellIndex start{x(rng), y(rng)}, goal{x(rng), y(rng)};
      Path direct, towards;
      const PlanResult d = planner.plan(start, goal, direct);
      const PlanResult t = planner.planTowards(start, goal, towards);
      if (d.error != PlanError::kGoalOccupied && d.error != PlanError::kNoPath) {
        // Anything else is exactly plan()'s answer.
        EXPECT_EQ(t.error, d.error) << "seed " << seed;
        EXPECT_FALSE(t.partial);
        EXPECT_EQ(towards.cells, direct.cells);
        if (d.ok()) ++full;
        continue;
      }
      ASSERT_TRUE(t.ok()) << "seed " << seed << " " << planErrorName(t.error);
      EXPECT_TRUE(t.partial);
      // Brute force: every reachable cell, nearest to the goal, ties by cost then index.
      const std::vector<double> dist =
          dijkstraAll(planner, g, t.start, -1, cfg.allow_corner_cutting);
      int best = -1;
      long best_d2 = 0;
      for (int i = 0; i < static_cast<int>(dist.size()); ++i) {
        if (std::isinf(dist[static_cast<std::size_t>(i)])) continue;
        const long dx = i % 36 - goal.ix, dy = i / 36 - goal.iy, d2 = dx * dx + dy * dy;
        if (best < 0 || d2 < best_d2 ||
            (d2 == best_d2 &&
             dist[static_cast<std::size_t>(i)] < dist[static_cast<std::size_t>(best)])) {
          best = i;
          best_d2 = d2;
        }
      }
      ASSERT_GE(best, 0);
      EXPECT_EQ(t.goal, (CellIndex{best % 36, best / 36})) << "seed " << seed;
      const double ref = dist[static_cast<std::size_t>(best)];
      EXPECT_NEAR(t.cost, ref, 1e-9 * std::max(1.0, ref)) << "seed " << seed;
      ASSERT_FALSE(towards.cells.empty());
      EXPECT_EQ(towards.cells.front(), t.start);
      EXPECT_EQ(towards.cells.back(), t.goal);
      EXPECT_NEAR(checkPath(planner, g, towards, cfg.allow_corner_cutting), t.cost, 1e-9);
      ++partial;
    }
  }
  EXPECT_GT(partial, 100);
  EXPECT_GT(full, 100);
}

TEST(AStarPlanner, PlanTowardsStopsAtAWallBeforeAnUnmappedGoal) {
  // A corridor y = 0..4 open for x < 20; beyond, nothing navigable (unmapped). Goal at (30, 2).
  Grid g = emptyGrid(40, 5);
  for (int iy = 0; iy < 5; ++iy)
    for (int ix = 20; ix < 40; ++ix) g.navigable[static_cast<std::size_t>(iy) * 40 + ix] = 0;
  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  Path p;
  EXPECT_EQ(planner.plan({2, 2}, {30, 2}, p).error, PlanError::kGoalOccupied);
  const PlanResult r = planner.planTowards({2, 2}, {30, 2}, p);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.partial);
  EXPECT_EQ(r.goal, (CellIndex{19, 2}));
  EXPECT_EQ(p.cells.back(), (CellIndex{19, 2}));
  // Out-of-grid goals and blocked starts are still errors.
  EXPECT_EQ(planner.planTowards({2, 2}, {40, 2}, p).error, PlanError::kGoalOutOfBounds);
  EXPECT_EQ(planner.planWorldTowards(0.25, 0.25, 1e9, 0.25, p).error, PlanError::kGoalOutOfBounds);
  EXPECT_EQ(planner.planTowards({30, 2}, {2, 2}, p).error, PlanError::kStartOccupied);
}

TEST(AStarPlanner, ProximityCostKeepsThePathAwayFromObstacles) {
  // A pillar between start and goal in open space: with a proximity cost the path keeps more
  // clearance than the pure shortest path.
  Grid g = emptyGrid(60, 60);
  for (int iy = 25; iy <= 34; ++iy)
    for (int ix = 28; ix <= 31; ++ix) block(g, ix, iy);
  auto clearance = [&](double weight) {
    PlannerConfig cfg;
    cfg.obstacle_cost_weight = weight;
    cfg.obstacle_influence_m = 1.0;
    AStarPlanner planner;
    EXPECT_TRUE(planner.setConfig(cfg).isOk());
    EXPECT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
    Path p;
    EXPECT_TRUE(planner.plan({10, 30}, {50, 30}, p).ok());
    // Measure clearance with a zero-weight planner's distance field (same obstacles).
    double min_d = std::numeric_limits<double>::infinity();
    for (const auto& c : p.cells)
      min_d = std::min<double>(min_d, planner.obstacleDistanceM(c.iy * 60 + c.ix));
    return std::pair{min_d, p.length_m};
  };
  const auto [d0, len0] = clearance(0.0);
  const auto [d5, len5] = clearance(5.0);
  EXPECT_LT(d0, 0.15);
  EXPECT_GT(d5, 0.4);
  EXPECT_GT(len5, len0);
}

TEST(AStarPlanner, ErrorTaxonomy) {
  Grid g = emptyGrid(20, 20);
  for (int iy = 0; iy < 20; ++iy) block(g, 10, iy);  // Wall splits the map.
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 3; ++ix) block(g, ix, iy);  // Occupied corner block.
  Path p;
  AStarPlanner no_map;
  EXPECT_EQ(no_map.plan({1, 1}, {2, 2}, p).error, PlanError::kNoMap);
  EXPECT_FALSE(no_map.plan({1, 1}, {2, 2}, p).status().isOk());

  PlannerConfig cfg;
  cfg.snap_radius_m = 0.0;
  AStarPlanner planner;
  ASSERT_TRUE(planner.setConfig(cfg).isOk());
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  EXPECT_EQ(planner.plan({-1, 5}, {5, 5}, p).error, PlanError::kStartOutOfBounds);
  EXPECT_EQ(planner.plan({5, 5}, {5, 20}, p).error, PlanError::kGoalOutOfBounds);
  EXPECT_EQ(planner.plan({1, 1}, {5, 5}, p).error, PlanError::kStartOccupied);
  EXPECT_EQ(planner.plan({5, 5}, {1, 1}, p).error, PlanError::kGoalOccupied);
  const auto none = planner.plan({5, 5}, {15, 5}, p);
  EXPECT_EQ(none.error, PlanError::kNoPath);
  EXPECT_EQ(none.status().code(), ErrorCode::kUnavailable);
  EXPECT_TRUE(p.cells.empty());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(planner.planWorld(nan, 0, 0, 0, p).error, PlanError::kStartOutOfBounds);
  EXPECT_EQ(planner.planWorld(0, 0, 1e300, 0, p).error, PlanError::kGoalOutOfBounds);

  cfg.max_expansions = 5;
  AStarPlanner limited;
  ASSERT_TRUE(limited.setConfig(cfg).isOk());
  ASSERT_TRUE(limited.setMap(g.geometry, g.navigable, g.occupied).isOk());
  EXPECT_EQ(limited.plan({4, 10}, {4, 19}, p).error, PlanError::kTimeout);
  // A timed-out search leaves the planner usable.
  EXPECT_TRUE(limited.plan({4, 10}, {5, 11}, p).ok());

  std::vector<std::uint8_t> short_layer(10, 1);
  EXPECT_EQ(planner.setMap(g.geometry, short_layer, g.occupied).code(), ErrorCode::kSizeMismatch);
  EXPECT_TRUE(planner.hasMap());  // The previous map stays.
  PlannerConfig bad;
  bad.snap_radius_m = -1;
  EXPECT_FALSE(planner.setConfig(bad).isOk());
}

TEST(AStarPlanner, SnapsStartAndGoalToTheNearestNavigableCell) {
  Grid g = emptyGrid(20, 20);
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 3; ++ix) block(g, ix, iy);
  PlannerConfig cfg;
  cfg.snap_radius_m = 0.25;  // 2.5 cells.
  AStarPlanner planner;
  ASSERT_TRUE(planner.setConfig(cfg).isOk());
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  Path p;
  auto r = planner.plan({1, 1}, {10, 10}, p);
  ASSERT_TRUE(r.ok());
  // Nearest free cells of (1, 1) are at distance 2: (3, 1) and (1, 3).
  EXPECT_TRUE(r.start == (CellIndex{3, 1}) || r.start == (CellIndex{1, 3}));
  EXPECT_EQ(p.cells.front(), r.start);
  r = planner.plan({10, 10}, {0, 0}, p);  // (0, 0) is 3 cells from free space: beyond 2.5.
  EXPECT_EQ(r.error, PlanError::kGoalOccupied);
}

TEST(AStarPlanner, ANewGridShapeWithTheSameCellCountIsHandled) {
  Grid square = emptyGrid(30, 30);  // Same 900 cells, shorter rows and columns.
  block(square, 15, 15);
  Grid tall = emptyGrid(10, 90);
  block(tall, 5, 45);
  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(square.geometry, square.navigable, square.occupied).isOk());
  ASSERT_TRUE(planner.setMap(tall.geometry, tall.navigable, tall.occupied).isOk());
  EXPECT_NEAR(planner.obstacleDistanceM(80 * 10 + 5), 3.5, 1e-5);
  Path p;
  const auto r = planner.plan({5, 1}, {5, 88}, p);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(checkPath(planner, tall, p, false), r.cost, 1e-9);
}

TEST(AStarPlanner, ReplanningReusesItsBuffers) {
  std::mt19937 rng(3);
  Grid g = randomGrid(rng, 80, 80, 0.15);
  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  const std::size_t bytes = planner.bufferBytes();
  Path p;
  p.cells.reserve(80 * 80);
  std::uniform_int_distribution<int> c(0, 79);
  for (int k = 0; k < 200; ++k) (void)planner.plan({c(rng), c(rng)}, {c(rng), c(rng)}, p);
  ASSERT_TRUE(planner.setMap(g.geometry, g.navigable, g.occupied).isOk());
  EXPECT_EQ(planner.bufferBytes(), bytes);
  EXPECT_EQ(p.cells.capacity(), 80u * 80u);
}

}  // namespace
}  // namespace divnav::nav
