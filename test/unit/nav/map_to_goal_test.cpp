// The navigation chain on a real BeliefMap: integrate -> exploration layers -> S_comb -> frontier
// and cluster candidates -> goal selection -> A* on N. Checks that the nav code reads the map
// library's layers with the right conventions.
#include <gtest/gtest.h>

#include <vector>

#include "divnav/map/belief_map.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/cluster_extractor.hpp"
#include "divnav/nav/frontier_extractor.hpp"
#include "divnav/nav/goal_selector.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav::nav {
namespace {

constexpr int kDim = 4;

BeliefMapConfig smallConfig() {
  BeliefMapConfig cfg;
  cfg.grid = {60, 60, 0.1};
  cfg.feature_dim = kDim;
  return cfg;
}

/// Explored square [20, 39]^2 (precision 10), observed ring out to [10, 49]^2 (precision 1), a
/// target patch (feature = the query) at [30, 32] x [22, 24], a wall at ix = 26 for iy in [30, 39].
CellMeasurements scene(const GridGeometry& g) {
  CellMeasurements m;
  m.feature_dim = kDim;
  for (int iy = 10; iy < 50; ++iy)
    for (int ix = 10; ix < 50; ++ix) {
      const bool inner = ix >= 20 && ix < 40 && iy >= 20 && iy < 40;
      const bool target = ix >= 30 && ix <= 32 && iy >= 22 && iy <= 24;
      const bool wall = ix == 26 && iy >= 30 && iy < 40;
      m.cell_index.push_back(g.linear({ix, iy}));
      m.precision.push_back(inner ? 10.0f : 1.0f);
      const float f[kDim] = {target ? 1.0f : 0.0f, target ? 0.0f : 1.0f, 0.0f, 0.0f};
      m.features.insert(m.features.end(), f, f + kDim);
      m.obstacle.push_back(wall ? 1.0f : 0.0f);
      m.obstacle_weight.push_back(1.0f);
    }
  return m;
}

TEST(MapToGoal, CandidatesFromARealBeliefMapLeadToAPlannedPath) {
  auto map = BeliefMap::create(smallConfig());
  ASSERT_TRUE(map.hasValue());
  const GridGeometry& g = map->grid();
  ASSERT_TRUE(map->integrate(scene(g)).isOk());
  SimilarityEngine engine(map->config());
  const std::vector<float> query = {1.0f, 0.0f, 0.0f, 0.0f};
  ASSERT_TRUE(engine.setQueries(query, 1).isOk());
  engine.update(*map);
  ExplorationLayers layers;
  computeExplorationLayers(*map, layers);
  EXPECT_EQ(layers.explored[g.linear({25, 25})], 1);
  EXPECT_EQ(layers.observed[g.linear({15, 15})], 1);
  EXPECT_EQ(layers.explored[g.linear({15, 15})], 0);
  EXPECT_EQ(layers.navigable[g.linear({26, 35})], 0);

  FrontierExtractor fx;
  ClusterExtractor cx;
  std::vector<NavCandidate> frontiers, clusters;
  ASSERT_TRUE(fx.extract(g, layers, engine.combined(), frontiers).isOk());
  ASSERT_TRUE(cx.extract(g, layers, engine.combined(), clusters).isOk());
  // The explored square's boundary: one ring, opened where the dilated wall meets the bottom side.
  EXPECT_EQ(frontiers.size(), 1u);
  EXPECT_EQ(fx.frontierMask()[g.linear({26, 39})], 0);
  EXPECT_EQ(fx.frontierMask()[g.linear({30, 39})], 1);
  // Everything observed so far was also searched for this query (c_chk grows with c).
  EXPECT_TRUE(clusters.empty());

  // A new query: C is reset, the target patch becomes a cluster and wins over the frontier.
  map->resetChecked();
  computeExplorationLayers(*map, layers);
  ASSERT_TRUE(cx.extract(g, layers, engine.combined(), clusters).isOk());
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].cell, (CellIndex{31, 23}));
  EXPECT_EQ(clusters[0].size_cells, 9);
  EXPECT_NEAR(clusters[0].score, 2.0f, 1e-5f);

  std::vector<NavCandidate> all = frontiers;
  all.insert(all.end(), clusters.begin(), clusters.end());
  GoalSelector selector;
  const double start_x = g.centerX(22), start_y = g.centerY(36);
  auto decision = selector.select(all, Pose2D{start_x, start_y, 0.0});
  ASSERT_TRUE(decision.hasValue());
  ASSERT_TRUE(decision->goal);
  EXPECT_EQ(decision->goal->source, CandidateSource::kCluster);

  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(g, layers.navigable, layers.occupied).isOk());
  Path path;
  const auto r =
      planner.planWorld(start_x, start_y, decision->goal->x_m, decision->goal->y_m, path);
  ASSERT_TRUE(r.ok()) << planErrorName(r.error);
  EXPECT_EQ(path.cells.back(), (CellIndex{31, 23}));
  for (const auto& c : path.cells) EXPECT_EQ(layers.navigable[g.linear(c)], 1);
}

}  // namespace
}  // namespace divnav::nav
