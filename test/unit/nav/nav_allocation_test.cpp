// Steady-state allocation checks of the navigation hot paths: this binary replaces the global
// operator new/delete with counting versions (label nosan: sanitizers replace them too).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/cluster_extractor.hpp"
#include "divnav/nav/consensus_filter.hpp"
#include "divnav/nav/frontier_extractor.hpp"
#include "divnav/nav/goal_selector.hpp"
#include "divnav/nav/mission_state_machine.hpp"
#include "divnav/nav/path_follower.hpp"
#include "nav_test_grids.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);  // Counter only: no ordering needed.
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace divnav::nav {
namespace {

long allocations() { return g_allocations.load(std::memory_order_relaxed); }

TEST(NavAllocations, ReplanningAllocatesNothing) {
  const int n = 120;
  GridGeometry grid{n, n, 0.1};
  std::vector<std::uint8_t> navigable(n * n, 1), occupied(n * n, 0);
  std::mt19937 rng(5);
  std::bernoulli_distribution occ(0.2);
  for (int i = 0; i < n * n; ++i)
    if (occ(rng)) {
      occupied[i] = 1;
      navigable[i] = 0;
    }
  AStarPlanner planner;
  ASSERT_TRUE(planner.setMap(grid, navigable, occupied).isOk());
  Path path;
  path.cells.reserve(n * n);
  std::uniform_int_distribution<int> c(0, n - 1);
  std::vector<std::pair<CellIndex, CellIndex>> queries;
  for (int k = 0; k < 100; ++k) queries.push_back({{c(rng), c(rng)}, {c(rng), c(rng)}});
  int ok = 0;
  const long before = allocations();
  for (const auto& [s, t] : queries) ok += planner.plan(s, t, path).ok() ? 1 : 0;
  // Map updates on the same grid size reuse the buffers too.
  const Status s = planner.setMap(grid, navigable, occupied);
  const long after = allocations();
  ASSERT_TRUE(s.isOk());
  EXPECT_EQ(after - before, 0);
  EXPECT_GT(ok, 10);
}

TEST(NavAllocations, ExtractorsSelectorFilterAndMissionAllocateNothingInSteadyState) {
  testing::TestMap m = testing::blankMap(100, 100);
  testing::fillRect(m, 0, 0, 99, 99, 'o');
  testing::fillRect(m, 10, 10, 60, 60, 'E');
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.2f, 0.6f);
  for (float& v : m.s_comb) v = u(rng);
  FrontierExtractor fx;
  ClusterExtractor cx;
  GoalSelector selector;
  ConsensusFilter consensus(5.0, m.s_comb.size());
  MissionStateMachine mission;
  ASSERT_TRUE(mission.begin(3).isOk());
  PathFollower follower;
  std::vector<Waypoint> line = {{0, 0}, {1, 0}, {2, 0}};
  ASSERT_TRUE(follower.setPath(line).isOk());
  std::vector<NavCandidate> frontiers, clusters, all;
  frontiers.reserve(1024);
  clusters.reserve(1024);
  all.reserve(2048);
  auto cycle = [&] {
    EXPECT_TRUE(fx.extract(m.grid, m.layers, m.s_comb, frontiers).isOk());
    EXPECT_TRUE(cx.extract(m.grid, m.layers, m.s_comb, clusters).isOk());
    all.clear();
    all.insert(all.end(), frontiers.begin(), frontiers.end());
    all.insert(all.end(), clusters.begin(), clusters.end());
    EXPECT_TRUE(selector.select(all, Pose2D{0.0, 0.0, 0.0}).hasValue());
    EXPECT_TRUE(consensus.update(m.s_comb, m.layers.observed).isOk());
    MissionInput in;
    in.candidate_count = static_cast<int>(all.size());
    in.consensus_threshold = consensus.threshold();
    EXPECT_TRUE(mission.step(in).hasValue());
    EXPECT_TRUE(follower.nextAction({0.1, 0.0, 0.0}).hasValue());
  };
  cycle();  // Sizes the buffers.
  const long before = allocations();
  for (int k = 0; k < 5; ++k) cycle();
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_FALSE(frontiers.empty());
  EXPECT_FALSE(clusters.empty());
}

}  // namespace
}  // namespace divnav::nav
