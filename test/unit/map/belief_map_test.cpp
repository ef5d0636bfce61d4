#include "divnav/map/belief_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace divnav {
namespace {

BeliefMapConfig smallConfig(int dim = 3) {
  BeliefMapConfig c;
  c.grid = {40, 30, 0.1};
  c.feature_dim = dim;
  c.tile_size_cells = 8;
  return c;
}

CellMeasurements oneCell(int index, std::vector<float> f, float c, float o, float w) {
  CellMeasurements m;
  m.feature_dim = static_cast<int>(f.size());
  m.cell_index = {index};
  m.precision = {c};
  m.features = std::move(f);
  m.obstacle = {o};
  m.obstacle_weight = {w};
  return m;
}

TEST(BeliefMap, CreateRejectsBadConfig) {
  auto c = smallConfig();
  c.feature_dim = 0;
  EXPECT_FALSE(BeliefMap::create(c).hasValue());
  c = smallConfig();
  c.grid.cell_size_m = -1;
  EXPECT_FALSE(BeliefMap::create(c).hasValue());
  c = smallConfig();
  c.tile_size_cells = 0;
  EXPECT_FALSE(BeliefMap::create(c).hasValue());
}

TEST(BeliefMap, InformationFilterFusionByHand) {
  auto map = std::move(*BeliefMap::create(smallConfig()));
  const CellIndex cell{5, 7};
  const int idx = map.grid().linear(cell);
  ASSERT_TRUE(map.integrate(oneCell(idx, {1, 0, 0}, 0.5f, 1.0f, 0.5f)).isOk());
  // First update: F = F_new, c = 0.5, O = o_new (c_old = 0).
  std::vector<float> f(3);
  map.feature(cell, f);
  EXPECT_FLOAT_EQ(f[0], 1.0f);
  EXPECT_FLOAT_EQ(map.precision(cell), 0.5f);
  EXPECT_FLOAT_EQ(map.checkedPrecision(cell), 0.5f);
  EXPECT_FLOAT_EQ(map.obstacle(cell), 1.0f);
  ASSERT_TRUE(map.integrate(oneCell(idx, {0, 1, 0}, 1.5f, 0.0f, 0.25f)).isOk());
  // F = (0.5 * (1,0,0) + 1.5 * (0,1,0)) / 2 = (0.25, 0.75, 0); c = 2.0.
  // O = (c_old O + w o) / (c_old + w) = (0.5 * 1 + 0.25 * 0) / 0.75 = 2/3.
  map.feature(cell, f);
  EXPECT_FLOAT_EQ(f[0], 0.25f);
  EXPECT_FLOAT_EQ(f[1], 0.75f);
  EXPECT_FLOAT_EQ(f[2], 0.0f);
  EXPECT_FLOAT_EQ(map.precision(cell), 2.0f);
  EXPECT_FLOAT_EQ(map.checkedPrecision(cell), 2.0f);
  EXPECT_NEAR(map.obstacle(cell), 2.0f / 3.0f, 1e-6);
  map.resetChecked();
  EXPECT_FLOAT_EQ(map.checkedPrecision(cell), 0.0f);
  EXPECT_FLOAT_EQ(map.precision(cell), 2.0f);
}

TEST(BeliefMap, BadMeasurementsChangeNothing) {
  auto map = std::move(*BeliefMap::create(smallConfig()));
  ASSERT_TRUE(map.integrate(oneCell(10, {1, 0, 0}, 1.0f, 0.0f, 1.0f)).isOk());
  const auto gen = map.generation();
  const auto tiles = map.allocatedTiles().size();
  std::vector<CellMeasurements> bad;
  bad.push_back(oneCell(10, {1, 0}, 1.0f, 0.0f, 1.0f));          // wrong dim
  bad.push_back(oneCell(-1, {1, 0, 0}, 1.0f, 0.0f, 1.0f));       // out of range
  bad.push_back(oneCell(40 * 30, {1, 0, 0}, 1.0f, 0.0f, 1.0f));  // out of range
  bad.push_back(oneCell(500, {NAN, 0, 0}, 1.0f, 0.0f, 1.0f));    // NaN feature
  bad.push_back(oneCell(500, {1, 0, 0}, -1.0f, 0.0f, 1.0f));     // negative precision
  bad.push_back(oneCell(500, {1, 0, 0}, INFINITY, 0.0f, 1.0f));  // inf precision
  bad.push_back(oneCell(500, {1, 0, 0}, 1.0f, 2.0f, 1.0f));      // obstacle > 1
  auto dup = oneCell(500, {1, 0, 0}, 1.0f, 0.0f, 1.0f);
  dup.cell_index.push_back(500);
  dup.precision.push_back(1.0f);
  dup.features.insert(dup.features.end(), {1, 0, 0});
  dup.obstacle.push_back(0);
  dup.obstacle_weight.push_back(0);
  bad.push_back(dup);  // repeated cell
  auto short_arrays = oneCell(500, {1, 0, 0}, 1.0f, 0.0f, 1.0f);
  short_arrays.obstacle.clear();
  bad.push_back(short_arrays);  // sizes disagree
  for (const auto& m : bad) {
    const Status s = map.integrate(m);
    EXPECT_FALSE(s.isOk());
    EXPECT_FALSE(s.message().empty());
  }
  EXPECT_EQ(map.generation(), gen);
  EXPECT_EQ(map.allocatedTiles().size(), tiles);
  EXPECT_FLOAT_EQ(map.precision(map.grid().fromLinear(500)), 0.0f);
  // A duplicate must not leave marks behind: the same cell is accepted afterwards.
  EXPECT_TRUE(map.integrate(oneCell(500, {1, 0, 0}, 1.0f, 0.0f, 1.0f)).isOk());
}

TEST(BeliefMap, TilesAllocatedOnFirstTouchOnly) {
  auto map = std::move(*BeliefMap::create(smallConfig()));
  EXPECT_EQ(map.allocatedTiles().size(), 0u);
  const std::size_t empty_bytes = map.memoryBytes();
  ASSERT_TRUE(map.integrate(oneCell(map.grid().linear({1, 1}), {1, 0, 0}, 1, 0, 0)).isOk());
  ASSERT_TRUE(map.integrate(oneCell(map.grid().linear({2, 3}), {1, 0, 0}, 1, 0, 0)).isOk());
  EXPECT_EQ(map.allocatedTiles().size(), 1u);
  ASSERT_TRUE(map.integrate(oneCell(map.grid().linear({39, 29}), {1, 0, 0}, 1, 0, 0)).isOk());
  EXPECT_EQ(map.allocatedTiles().size(), 2u);
  EXPECT_GT(map.memoryBytes(), empty_bytes + 2 * 64 * 3 * sizeof(float));
}

// Issue 10, defect 6a: OneMap's region (px - 10 .. px + 9 around the robot's cell, wherever in
// the cell the robot stands) and the bonus on the checked precision too (the footprint counts as
// searched for the first query).
TEST(BeliefMap, FootprintBonusIsOneMapsRegionOnPrecisionAndChecked) {
  BeliefMapConfig c = smallConfig();
  c.grid = {100, 100, 0.1};
  auto map = std::move(*BeliefMap::create(c));
  ASSERT_TRUE(map.addFootprintBonus(0.0, 0.0, 1.0, 10.0f).isOk());  // robot cell (50, 50)
  MapCounts counts = map.counts();
  EXPECT_EQ(counts.observed, 400);  // 20 x 20 cells of 0.1 m
  EXPECT_EQ(counts.explored, 400);  // 1 / 10 < 0.2
  EXPECT_EQ(counts.checked, 400);   // and searched
  EXPECT_FLOAT_EQ(map.precision({40, 40}), 10.0f);
  EXPECT_FLOAT_EQ(map.checkedPrecision({40, 40}), 10.0f);
  EXPECT_FLOAT_EQ(map.precision({59, 59}), 10.0f);
  EXPECT_FLOAT_EQ(map.precision({39, 40}), 0.0f);
  EXPECT_FLOAT_EQ(map.precision({60, 40}), 0.0f);
  // In the upper half of cell (50, 51) (cell centres within 1 m would shift the square by one):
  // still anchored on the cell, 41 .. 60 in y.
  auto upper = std::move(*BeliefMap::create(c));
  ASSERT_TRUE(upper.addFootprintBonus(0.05, 0.18, 1.0, 10.0f).isOk());
  EXPECT_FLOAT_EQ(upper.precision({40, 41}), 10.0f);
  EXPECT_FLOAT_EQ(upper.precision({59, 60}), 10.0f);
  EXPECT_FLOAT_EQ(upper.precision({50, 40}), 0.0f);
  EXPECT_FLOAT_EQ(upper.precision({50, 61}), 0.0f);
  EXPECT_EQ(upper.counts().observed, 400);
  // OneMap's metric_to_px adds 1e-9 before truncating: 0.3 m is cell 53, although 0.3 / 0.1 is
  // 2.9999999999999996 in doubles.
  auto edge = std::move(*BeliefMap::create(c));
  ASSERT_TRUE(edge.addFootprintBonus(0.3, 0.0, 1.0, 10.0f).isOk());
  EXPECT_FLOAT_EQ(edge.precision({43, 50}), 10.0f);
  EXPECT_FLOAT_EQ(edge.precision({42, 50}), 0.0f);
  // At the border: clipped to the grid.
  auto corner = std::move(*BeliefMap::create(c));
  ASSERT_TRUE(corner.addFootprintBonus(-4.95, -4.95, 1.0, 10.0f).isOk());  // cell (0, 0)
  EXPECT_EQ(corner.counts().observed, 100);
  EXPECT_FALSE(map.addFootprintBonus(NAN, 0.0, 1.0, 10.0f).isOk());
  EXPECT_FALSE(map.addFootprintBonus(0.0, 0.0, -1.0, 10.0f).isOk());
}

TEST(BeliefMap, LayerThresholdsAreOneMapsComparisons) {
  auto map = std::move(*BeliefMap::create(smallConfig()));
  EXPECT_FALSE(map.isObserved(0.0f));
  EXPECT_TRUE(map.isObserved(1e-6f));
  EXPECT_FALSE(map.isExplored(5.0f));  // 1 / 5 = 0.2 is not < 0.2
  EXPECT_TRUE(map.isExplored(5.01f));
  EXPECT_FALSE(map.isOccupied(0.4f));
  EXPECT_TRUE(map.isOccupied(0.41f));
}

TEST(BeliefMap, Float16StorageApproximatesFloat32) {
  auto c32 = smallConfig(16);
  auto c16 = c32;
  c16.storage = FeatureStorage::kFloat16;
  auto m32 = std::move(*BeliefMap::create(c32));
  auto m16 = std::move(*BeliefMap::create(c16));
  for (int step = 0; step < 5; ++step) {
    std::vector<float> f(16);
    for (int k = 0; k < 16; ++k) f[k] = std::sin(0.3f * k + step);
    auto m = oneCell(77, f, 0.3f + step, 0, 0);
    ASSERT_TRUE(m32.integrate(m).isOk());
    ASSERT_TRUE(m16.integrate(m).isOk());
  }
  std::vector<float> a(16), b(16);
  m32.feature(m32.grid().fromLinear(77), a);
  m16.feature(m16.grid().fromLinear(77), b);
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(a[k], b[k], 3e-3);
  EXPECT_LT(m16.memoryBytes(), m32.memoryBytes());
}

TEST(BeliefMap, PutTileValidatesSizes) {
  auto map = std::move(*BeliefMap::create(smallConfig()));
  MapTile t;
  t.tile_x = 1;
  t.tile_y = 2;
  t.precision.assign(64, 1.0f);
  t.checked_precision.assign(64, 0.0f);
  t.obstacle.assign(64, 0.0f);
  t.features_f32.assign(64 * 3, 0.5f);
  ASSERT_TRUE(map.putTile(t).isOk());
  EXPECT_FLOAT_EQ(map.precision({8, 16}), 1.0f);
  t.features_f32.pop_back();
  EXPECT_EQ(map.putTile(t).code(), ErrorCode::kSizeMismatch);
  t.tile_x = 99;
  EXPECT_FALSE(map.putTile(t).isOk());
}

}  // namespace
}  // namespace divnav
