#include "divnav/nav/frontier_extractor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "nav_test_grids.hpp"

namespace divnav::nav {
namespace {

using testing::blankMap;
using testing::fillRect;
using testing::TestMap;

std::vector<NavCandidate> extract(FrontierExtractor& fx, const TestMap& m) {
  std::vector<NavCandidate> out;
  const Status s = fx.extract(m.grid, m.layers, m.s_comb, out);
  EXPECT_TRUE(s.isOk()) << s.toString();
  return out;
}

// Explored left part (columns 0..9), observed-not-explored right part.
TestMap halfExplored(int size_x, int size_y, double cell = 0.1) {
  TestMap m = blankMap(size_x, size_y, cell);
  fillRect(m, 0, 0, 9, size_y - 1, 'E');
  fillRect(m, 10, 0, size_x - 1, size_y - 1, 'o');
  return m;
}

TEST(FrontierExtractor, StraightBoundaryGivesOneSegmentWithMidpointGoal) {
  TestMap m = halfExplored(20, 10);
  FrontierExtractor fx;
  const auto out = extract(fx, m);
  ASSERT_EQ(out.size(), 1u);
  // Column 9, rows 1..8 (rows 0 and 9 have cells outside the grid in their 3x3 neighbourhood).
  EXPECT_EQ(out[0].size_cells, 8);
  EXPECT_EQ(fx.lastStats().frontier_cells, 8);
  EXPECT_EQ(out[0].cell.ix, 9);
  EXPECT_TRUE(out[0].cell.iy == 4 || out[0].cell.iy == 5) << out[0].cell.iy;
  EXPECT_EQ(out[0].source, CandidateSource::kFrontier);
  EXPECT_DOUBLE_EQ(out[0].x_m, m.grid.centerX(9));
  EXPECT_DOUBLE_EQ(out[0].y_m, m.grid.centerY(out[0].cell.iy));
  for (int iy = 0; iy < 10; ++iy) {
    EXPECT_EQ(fx.frontierMask()[iy * 20 + 9], (iy >= 1 && iy <= 8) ? 1 : 0) << iy;
    EXPECT_EQ(fx.frontierMask()[iy * 20 + 8], 0);
  }
  // All S = 0: score is the offset.
  EXPECT_FLOAT_EQ(out[0].score, 1.0f);
}

TEST(FrontierExtractor, ScoreIsMaxOverReachableObservedUnexploredCellsWithinRadius) {
  TestMap m = halfExplored(60, 10);
  FrontierExtractor fx;
  auto base = extract(fx, m);
  ASSERT_EQ(base.size(), 1u);
  const int gy = base[0].cell.iy;
  m.setS(9 + 21, gy, 0.5f);  // 21 steps from the goal: counted.
  m.setS(9 + 36, gy, 0.9f);  // 36 steps: beyond 25.
  m.setS(5, gy, 0.95f);      // Inside E: never counted.
  auto out = extract(fx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 1.5f);
  // Exactly at the reach: 25 steps counted, 26 not.
  m.setS(9 + 25, gy, 0.7f);
  m.setS(9 + 26, gy, 0.8f);
  out = extract(fx, m);
  EXPECT_FLOAT_EQ(out[0].score, 1.7f);
}

TEST(FrontierExtractor, ReachScalesWithCellSize) {
  // At 0.2 m, 2.5 m is round(12.5) = 13 steps.
  TestMap m = halfExplored(40, 10, 0.2);
  FrontierExtractor fx;
  const auto base = extract(fx, m);
  ASSERT_EQ(base.size(), 1u);
  const int gy = base[0].cell.iy;
  m.setS(9 + 13, gy, 0.4f);
  m.setS(9 + 14, gy, 0.6f);
  const auto out = extract(fx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 1.4f);
}

TEST(FrontierExtractor, BfsDoesNotPassWallsButCountsObstacleCellsItTouches) {
  TestMap m = halfExplored(40, 12);
  fillRect(m, 14, 0, 14, 11, '%');  // Wall of occupied, observed-not-explored cells.
  FrontierExtractor fx;
  const auto base = extract(fx, m);
  ASSERT_EQ(base.size(), 1u);
  const int gy = base[0].cell.iy;
  m.setS(20, gy, 0.9f);  // Behind the wall: unreachable.
  m.setS(14, gy, 0.3f);  // The wall cell itself (an object, say): touched, counted.
  const auto out = extract(fx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 1.3f);
}

TEST(FrontierExtractor, SmallPocketsAreFilledLargeOnesAreFrontiers) {
  TestMap m = blankMap(40, 40);
  fillRect(m, 0, 0, 39, 39, 'E');
  fillRect(m, 5, 5, 7, 7, 'o');      // 9 cells = 0.09 m^2: filled.
  fillRect(m, 20, 20, 31, 31, 'o');  // 144 cells = 1.44 m^2: kept.
  FrontierExtractor fx;
  auto out = extract(fx, m);
  EXPECT_EQ(fx.lastStats().pockets_filled, 1);
  EXPECT_EQ(fx.lastStats().pocket_cells_filled, 9);
  EXPECT_EQ(fx.filledExplored()[6 * 40 + 6], 1);
  ASSERT_EQ(out.size(), 1u);
  // The 4-neighbour ring of the big pocket: 4 sides x 12 cells, one 8-connected segment.
  EXPECT_EQ(out[0].size_cells, 48);
  for (int iy = 3; iy <= 9; ++iy)
    for (int ix = 3; ix <= 9; ++ix) EXPECT_EQ(fx.frontierMask()[iy * 40 + ix], 0);

  // Without pocket filling the small pocket's ring (4 x 3 cells) is a second segment.
  FrontierConfig cfg;
  cfg.min_pocket_area_m2 = 0.0;
  ASSERT_TRUE(fx.setConfig(cfg).isOk());
  out = extract(fx, m);
  EXPECT_EQ(fx.lastStats().pockets_filled, 0);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].size_cells + out[1].size_cells, 48 + 12);
}

TEST(FrontierExtractor, PocketTouchingTheBorderIsNotFilled) {
  TestMap m = blankMap(30, 30);
  fillRect(m, 0, 0, 29, 29, 'E');
  fillRect(m, 0, 10, 2, 12, 'o');  // 9 cells, on the border: not a pocket.
  FrontierExtractor fx;
  const auto out = extract(fx, m);
  EXPECT_EQ(fx.lastStats().pockets_filled, 0);
  EXPECT_EQ(out.size(), 1u);
}

TEST(FrontierExtractor, OnlyTheLargestExploredRegionContributes) {
  TestMap m = blankMap(40, 20);
  fillRect(m, 0, 0, 39, 19, 'o');
  fillRect(m, 2, 2, 15, 17, 'E');   // 14 x 16 = 224 cells.
  fillRect(m, 25, 5, 30, 10, 'E');  // 36 cells.
  FrontierExtractor fx;
  const auto out = extract(fx, m);
  EXPECT_EQ(fx.lastStats().largest_region_cells, 224);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LE(out[0].cell.ix, 15);
  for (int iy = 0; iy < 20; ++iy)
    for (int ix = 20; ix < 40; ++ix) EXPECT_EQ(fx.frontierMask()[iy * 40 + ix], 0);
}

TEST(FrontierExtractor, CellsNearObstaclesAreDroppedAndSplitTheSegment) {
  TestMap m = halfExplored(20, 21);
  testing::setCell(m, 8, 10, '#');  // Next to the boundary column 9: rows 9..11 lose column 9.
  FrontierExtractor fx;
  const auto out = extract(fx, m);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].size_cells, 8);  // Rows 1..8.
  EXPECT_EQ(out[1].size_cells, 8);  // Rows 12..19.
  EXPECT_EQ(fx.lastStats().frontier_cells, 16);
}

TEST(FrontierExtractor, SmallSegmentsAreDropped) {
  TestMap m = halfExplored(20, 5);  // Rows 1..3: 3 frontier cells.
  FrontierExtractor fx;
  EXPECT_EQ(extract(fx, m).size(), 1u);
  FrontierConfig cfg;
  cfg.min_segment_cells = 4;
  ASSERT_TRUE(fx.setConfig(cfg).isOk());
  EXPECT_TRUE(extract(fx, m).empty());
  EXPECT_EQ(fx.lastStats().frontier_cells, 3);
}

TEST(FrontierExtractor, BoundaryToUnobservedIsNotAFrontier) {
  TestMap m = blankMap(20, 10);
  fillRect(m, 0, 0, 9, 9, 'E');  // Right half stays unobserved '.'.
  FrontierExtractor fx;
  EXPECT_TRUE(extract(fx, m).empty());
}

TEST(FrontierExtractor, LShapedSegmentGoalIsAtHalfArcLength) {
  // Explored square 10x10 in the corner of an observed map: the boundary is an L of 9 + 9 cells
  // (3x3 rule drops the ends at the map border). The arc-length midpoint is near the corner.
  TestMap m = blankMap(30, 30);
  fillRect(m, 0, 0, 29, 29, 'o');
  fillRect(m, 0, 0, 9, 9, 'E');
  FrontierExtractor fx;
  const auto out = extract(fx, m);
  ASSERT_EQ(out.size(), 1u);
  // Cells: column 9 rows 1..9 and row 9 columns 1..8: 17 cells. The longest geodesic from (9, 1)
  // to (1, 9) cuts the corner with one diagonal step (7 + sqrt 2 + 7 = 15.41 cells); its half
  // length 7.71 is 0.71 from both (9, 8) and (8, 9), the cells beside the corner.
  EXPECT_EQ(out[0].size_cells, 17);
  EXPECT_TRUE(out[0].cell == (CellIndex{9, 8}) || out[0].cell == (CellIndex{8, 9}))
      << out[0].cell.ix << "," << out[0].cell.iy;
}

TEST(FrontierExtractor, BadInputIsRejectedAndOutputEmpty) {
  TestMap m = halfExplored(20, 10);
  FrontierExtractor fx;
  std::vector<NavCandidate> out(3);
  auto s = fx.extract(m.grid, m.layers, std::span<const float>(m.s_comb).first(10), out);
  EXPECT_EQ(s.code(), ErrorCode::kSizeMismatch);
  EXPECT_TRUE(out.empty());
  TestMap small = halfExplored(19, 10);
  s = fx.extract(m.grid, small.layers, m.s_comb, out);
  EXPECT_EQ(s.code(), ErrorCode::kSizeMismatch);
  m.s_comb[3] = std::numeric_limits<float>::quiet_NaN();
  s = fx.extract(m.grid, m.layers, m.s_comb, out);
  EXPECT_EQ(s.code(), ErrorCode::kNonFinite);
  FrontierConfig bad;
  bad.bfs_radius_m = -1.0;
  EXPECT_EQ(fx.setConfig(bad).code(), ErrorCode::kInvalidArgument);
  EXPECT_DOUBLE_EQ(fx.config().bfs_radius_m, 2.5);
}

}  // namespace
}  // namespace divnav::nav
