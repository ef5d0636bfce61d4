// Steady state of the relation operators (issue 17): after RelationScratch::reserve(), applying
// every mapped kind to a dense S_comb per tick does not call malloc (test/support/malloc_counter
// interposes glibc's malloc; label nosan).
#include <gtest/gtest.h>

#include <vector>

#include "divnav/query/relation_operators.hpp"
#include "malloc_counter.hpp"

namespace divnav {
namespace {

TEST(RelationOperatorsAllocation, PerTickApplicationDoesNotAllocate) {
  const RelationGrid grid{64, 48, 0.1f};
  RelationScratch scratch;
  ASSERT_TRUE(scratch.reserve(grid.size_x, grid.size_y).isOk());
  std::vector<float> s_comb(grid.cells(), 0.25f);
  // One bump each (assigned through data(): GCC's -Wnull-dereference misreads indexing here).
  std::vector<float> x(grid.cells(), 0.0f);
  std::vector<float> y(grid.cells(), 0.0f);
  ASSERT_EQ(x.size(), grid.cells());
  float* xs = x.data();
  float* ys = y.data();
  if (xs == nullptr || ys == nullptr) return;
  xs[5 * 64 + 7] = 0.9f;
  ys[40 * 64 + 60] = 0.8f;
  const RelationOperatorConfig config;
  long allocations = 0;
  int ok = 0;
  for (int tick = 0; tick < 5; ++tick) {
    testing::CountAllocations count;
    for (RelationKind kind : {RelationKind::kNegativeContainment, RelationKind::kNegativeProximity,
                              RelationKind::kFarFrom, RelationKind::kBetween}) {
      RelationOperatorReport report;
      ok += applyRelation(grid, kind, {x.data(), y.data()}, -1.0f, config, scratch, s_comb.data(),
                          s_comb.data(), &report)
                    .isOk()
                ? 1
                : 0;
    }
    allocations += count.count();
  }
  EXPECT_EQ(ok, 20);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace divnav
