#include "divnav/nav/cluster_extractor.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "nav_test_grids.hpp"

namespace divnav::nav {
namespace {

using testing::blankMap;
using testing::fillRect;
using testing::TestMap;

std::vector<NavCandidate> extract(ClusterExtractor& cx, const TestMap& m) {
  std::vector<NavCandidate> out;
  const Status s = cx.extract(m.grid, m.layers, m.s_comb, out);
  EXPECT_TRUE(s.isOk()) << s.toString();
  return out;
}

TestMap explored(int n) {
  TestMap m = blankMap(n, n);
  fillRect(m, 0, 0, n - 1, n - 1, 'E');
  return m;
}

/// A 3x3 blob with centre value `peak` and ring value `ring`.
void blob(TestMap& m, int cx, int cy, float peak, float ring) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) m.setS(cx + dx, cy + dy, (dx || dy) ? ring : peak);
}

TEST(ClusterExtractor, OneBlobGivesOneClusterAtItsCentreScoredByPeak) {
  TestMap m = explored(30);
  blob(m, 12, 17, 0.6f, 0.55f);  // Normalised: peak 1, ring 0.917 >= 0.8.
  ClusterExtractor cx;
  const auto out = extract(cx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].source, CandidateSource::kCluster);
  EXPECT_EQ(out[0].size_cells, 9);
  EXPECT_EQ(out[0].cell, (CellIndex{12, 17}));
  EXPECT_NEAR(out[0].x_m, m.grid.centerX(12), 1e-12);
  EXPECT_NEAR(out[0].y_m, m.grid.centerY(17), 1e-12);
  EXPECT_FLOAT_EQ(out[0].score, 1.6f);
  EXPECT_EQ(cx.lastStats().domain_cells, 900);
  EXPECT_EQ(cx.lastStats().local_maxima, 1);
}

TEST(ClusterExtractor, GrowingStopsBelowTheRatioOfTheLocalMaximum) {
  TestMap m = explored(30);
  blob(m, 12, 12, 1.0f, 0.75f);  // Ring below 0.8: only the peak, 1 cell -> dropped.
  ClusterExtractor cx;
  EXPECT_TRUE(extract(cx, m).empty());
  EXPECT_EQ(cx.lastStats().regions, 1);
  ClusterConfig cfg;
  cfg.grow_ratio = 0.7f;
  ASSERT_TRUE(cx.setConfig(cfg).isOk());
  const auto out = extract(cx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].size_cells, 9);
}

TEST(ClusterExtractor, TwoDistantBlobsAreTwoClustersInPeakOrder) {
  TestMap m = explored(40);
  blob(m, 8, 8, 0.5f, 0.45f);
  blob(m, 30, 30, 0.7f, 0.65f);
  ClusterExtractor cx;
  const auto out = extract(cx, m);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].cell, (CellIndex{30, 30}));
  EXPECT_EQ(out[1].cell, (CellIndex{8, 8}));
  EXPECT_FLOAT_EQ(out[0].score, 1.7f);
  EXPECT_FLOAT_EQ(out[1].score, 1.5f);
  // The lower blob normalises to 0.71 (peak), 0.64 ring: grows to 0.8 x 0.71 = 0.57.
  EXPECT_EQ(out[1].size_cells, 9);
}

TEST(ClusterExtractor, LowerPeakInsideTheWindowIsNotALocalMaximum) {
  TestMap m = explored(40);
  blob(m, 10, 10, 0.9f, 0.85f);
  blob(m, 14, 10, 0.6f, 0.55f);  // 4 cells away: inside the 11x11 window of the first.
  ClusterExtractor cx;
  const auto out = extract(cx, m);
  EXPECT_EQ(cx.lastStats().local_maxima, 1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].cell, (CellIndex{10, 10}));
  // A smaller window separates them.
  ClusterConfig cfg;
  cfg.window_m = 0.4;  // h = 2
  ASSERT_TRUE(cx.setConfig(cfg).isOk());
  EXPECT_EQ(extract(cx, m).size(), 2u);
}

TEST(ClusterExtractor, SearchedCellsAreExcluded) {
  TestMap m = explored(30);
  blob(m, 12, 12, 0.6f, 0.55f);
  blob(m, 22, 22, 0.5f, 0.45f);
  fillRect(m, 10, 10, 14, 14, 'C');  // The higher blob is searched.
  ClusterExtractor cx;
  const auto out = extract(cx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].cell, (CellIndex{22, 22}));
  EXPECT_EQ(cx.lastStats().domain_cells, 900 - 25);
}

TEST(ClusterExtractor, NormalisationUsesOnlyExploredNotSearchedCells) {
  // Raw values all negative; the unexplored cells' values must not change anything.
  TestMap m = blankMap(30, 30);
  fillRect(m, 0, 0, 29, 14, 'E');
  fillRect(m, 0, 15, 29, 29, 'o');
  for (int iy = 0; iy < 30; ++iy)
    for (int ix = 0; ix < 30; ++ix) m.setS(ix, iy, -0.3f);
  blob(m, 10, 7, -0.1f, -0.13f);
  m.setS(20, 25, 0.9f);  // Outside E: ignored.
  ClusterExtractor cx;
  const auto out = extract(cx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].cell, (CellIndex{10, 7}));
  EXPECT_FLOAT_EQ(out[0].score, 0.9f);
  EXPECT_EQ(out[0].size_cells, 9);
}

TEST(ClusterExtractor, FlatOrEmptyDomainGivesNothing) {
  TestMap m = explored(20);
  ClusterExtractor cx;
  EXPECT_TRUE(extract(cx, m).empty());
  TestMap none = blankMap(20, 20);
  none.setS(3, 3, 0.9f);
  EXPECT_TRUE(extract(cx, none).empty());
  EXPECT_EQ(cx.lastStats().domain_cells, 0);
}

TEST(ClusterExtractor, CentreFarFromExploredOrInSearchedIsDropped) {
  // A ring-shaped region: its centroid falls in the middle, a searched cell -> dropped.
  TestMap m = explored(30);
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx)
      if (std::max(std::abs(dx), std::abs(dy)) == 2) m.setS(15 + dx, 15 + dy, 0.8f);
  testing::setCell(m, 15, 15, 'C');
  ClusterExtractor cx;
  EXPECT_TRUE(extract(cx, m).empty());
  EXPECT_EQ(cx.lastStats().regions, 1);
  // The same ring with an explored centre is kept.
  testing::setCell(m, 15, 15, 'E');
  const auto out = extract(cx, m);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].size_cells, 16);
  EXPECT_EQ(out[0].cell, (CellIndex{15, 15}));
  EXPECT_NEAR(out[0].x_m, m.grid.centerX(15), 1e-9);
}

TEST(ClusterExtractor, BadInputIsRejected) {
  TestMap m = explored(10);
  ClusterExtractor cx;
  std::vector<NavCandidate> out(2);
  m.s_comb[5] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(cx.extract(m.grid, m.layers, m.s_comb, out).code(), ErrorCode::kNonFinite);
  EXPECT_TRUE(out.empty());
  m.layers.checked.pop_back();
  EXPECT_EQ(cx.extract(m.grid, m.layers, m.s_comb, out).code(), ErrorCode::kSizeMismatch);
  ClusterConfig bad;
  bad.grow_ratio = 1.5f;
  EXPECT_FALSE(cx.setConfig(bad).isOk());
}

}  // namespace
}  // namespace divnav::nav
