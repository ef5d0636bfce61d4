#include "divnav/query/similarity_engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

BeliefMapConfig config(int dim, FeatureStorage storage = FeatureStorage::kFloat32) {
  BeliefMapConfig c;
  c.grid = {48, 40, 0.1};
  c.feature_dim = dim;
  c.tile_size_cells = 16;
  c.storage = storage;
  return c;
}

std::vector<float> unit(int dim, int hot) {
  std::vector<float> v(dim, 0.0f);
  v[hot] = 1.0f;
  return v;
}

CellMeasurements cells(const BeliefMap& map,
                       const std::vector<std::pair<CellIndex, std::vector<float>>>& items) {
  CellMeasurements m;
  m.feature_dim = map.featureDim();
  for (const auto& [c, f] : items) {
    m.cell_index.push_back(map.grid().linear(c));
    m.precision.push_back(1.0f);
    m.features.insert(m.features.end(), f.begin(), f.end());
    m.obstacle.push_back(0.0f);
    m.obstacle_weight.push_back(0.0f);
  }
  return m;
}

TEST(SimilarityEngine, DotProductsBlendAndUnobservedZero) {
  auto map = std::move(*BeliefMap::create(config(4)));
  // Cell A has a "table" feature, cell B half "table" half "remote".
  const float h = std::sqrt(0.5f);
  ASSERT_TRUE(map.integrate(cells(map, {{{3, 4}, {1, 0, 0, 0}}, {{20, 30}, {h, h, 0, 0}}})).isOk());
  SimilarityEngine engine(map.config());
  std::vector<float> q = unit(4, 1);  // remote
  const auto t = unit(4, 0);          // table
  q.insert(q.end(), t.begin(), t.end());
  ASSERT_TRUE(engine.setQueries(q, 2).isOk());
  const auto stats = engine.update(map);
  EXPECT_TRUE(stats.full_pass);
  const int a = map.grid().linear({3, 4}), b = map.grid().linear({20, 30}),
            u = map.grid().linear({40, 2});
  EXPECT_FLOAT_EQ(engine.similarity(0)[a], 0.0f);
  EXPECT_FLOAT_EQ(engine.similarity(1)[a], 1.0f);
  EXPECT_FLOAT_EQ(engine.similarity(0)[b], h);
  // S_comb = 0.9 min + 0.1 max: at A 0.9 * 0 + 0.1 * 1 = 0.1; at B both = h.
  EXPECT_FLOAT_EQ(engine.combined()[a], 0.1f);
  EXPECT_FLOAT_EQ(engine.intersection()[a], 0.0f);
  EXPECT_NEAR(engine.intersection()[b], h, 1e-7);
  EXPECT_NEAR(engine.combined()[b], h, 1e-7);
  EXPECT_FLOAT_EQ(engine.combined()[u], 0.0f);
}

TEST(SimilarityEngine, SingleQueryCombinedIsThatMapExactly) {
  auto map = std::move(*BeliefMap::create(config(3)));
  ASSERT_TRUE(map.integrate(cells(map, {{{1, 1}, {0.6f, 0.8f, 0.0f}}})).isOk());
  SimilarityEngine engine(map.config());
  const std::vector<float> q{0.0f, 0.6f, 0.8f};
  ASSERT_TRUE(engine.setQueries(q, 1).isOk());
  engine.update(map);
  EXPECT_EQ(engine.combined(), engine.similarity(0));
}

TEST(SimilarityEngine, IncrementalEqualsFullPassAndTouchesOnlyChangedCells) {
  const int dim = 24;
  auto map = std::move(*BeliefMap::create(config(dim)));
  SimilarityEngine incremental(map.config());
  std::vector<float> q(3 * dim);
  for (int i = 0; i < 3 * dim; ++i) q[i] = testing::hashUniform(i);
  for (int j = 0; j < 3; ++j) {
    double n = 0;
    for (int k = 0; k < dim; ++k) n += q[j * dim + k] * q[j * dim + k];
    for (int k = 0; k < dim; ++k) q[j * dim + k] /= static_cast<float>(std::sqrt(n));
  }
  ASSERT_TRUE(incremental.setQueries(q, 3).isOk());
  for (int step = 0; step < 6; ++step) {
    std::vector<std::pair<CellIndex, std::vector<float>>> items;
    for (int i = 0; i < 5; ++i) {
      std::vector<float> f(dim);
      for (int k = 0; k < dim; ++k) f[k] = testing::hashUniform(step * 1000 + i * 50 + k);
      items.push_back({{(step * 7 + i * 3) % 48, (step * 5 + i) % 40}, f});
    }
    ASSERT_TRUE(map.integrate(cells(map, items)).isOk());
    const auto stats = incremental.update(map);
    if (step > 0) {
      EXPECT_FALSE(stats.full_pass);
      EXPECT_EQ(stats.cells_recomputed, 5);
      EXPECT_EQ(incremental.lastChangedCells().size(), 5u);
    }
  }
  // Nothing changed: nothing recomputed. resetChecked changes no feature: nothing either.
  EXPECT_EQ(incremental.update(map).cells_recomputed, 0);
  map.resetChecked();
  EXPECT_EQ(incremental.update(map).cells_recomputed, 0);

  SimilarityEngine full(map.config());
  ASSERT_TRUE(full.setQueries(q, 3).isOk());
  full.update(map);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(full.similarity(j), incremental.similarity(j));
  EXPECT_EQ(full.combined(), incremental.combined());
}

TEST(SimilarityEngine, NewQuerySetTriggersFullPass) {
  auto map = std::move(*BeliefMap::create(config(2)));
  ASSERT_TRUE(map.integrate(cells(map, {{{1, 1}, {1, 0}}, {{30, 30}, {0, 1}}})).isOk());
  SimilarityEngine engine(map.config());
  ASSERT_TRUE(engine.setQueries(std::vector<float>{1, 0}, 1).isOk());
  engine.update(map);
  ASSERT_TRUE(engine.setQueries(std::vector<float>{0, 1}, 1).isOk());
  const auto stats = engine.update(map);
  EXPECT_TRUE(stats.full_pass);
  EXPECT_FLOAT_EQ(engine.similarity(0)[map.grid().linear({30, 30})], 1.0f);
  EXPECT_FLOAT_EQ(engine.similarity(0)[map.grid().linear({1, 1})], 0.0f);
}

TEST(SimilarityEngine, ExactAgainstReferenceOnIntegerValues) {
  for (FeatureStorage storage : {FeatureStorage::kFloat32, FeatureStorage::kFloat16}) {
    for (int dim : {1, 7, 64, 768}) {
      auto map = std::move(*BeliefMap::create(config(dim, storage)));
      std::vector<std::pair<CellIndex, std::vector<float>>> items;
      for (int i = 0; i < 20; ++i) {
        std::vector<float> f(dim);
        for (int k = 0; k < dim; ++k)
          f[k] = static_cast<float>(static_cast<int>(testing::hashUniform(i * 977 + k) * 8));
        items.push_back({{i * 2, i}, f});
      }
      ASSERT_TRUE(map.integrate(cells(map, items)).isOk());  // c_old = 0: F = F_new exactly
      // An integer-valued query is not unit norm: scale by a power of two kept exact... instead use
      // a one-hot query (exact) and compare every map against the double reference.
      SimilarityEngine engine(map.config());
      std::vector<float> q(dim, 0.0f);
      q[dim / 2] = 1.0f;
      ASSERT_TRUE(engine.setQueries(q, 1).isOk());
      engine.update(map);
      std::vector<float> f(dim);
      for (const auto& [c, feature] : items) {
        map.feature(c, f);
        EXPECT_EQ(engine.similarity(0)[map.grid().linear(c)],
                  similarityReference(f.data(), q.data(), dim));
        EXPECT_EQ(engine.similarity(0)[map.grid().linear(c)], feature[dim / 2]);
      }
    }
  }
}

TEST(SimilarityEngine, RejectsBadQueries) {
  SimilarityEngine engine(config(3));
  EXPECT_EQ(engine.setQueries(std::vector<float>{1, 0}, 1).code(), ErrorCode::kSizeMismatch);
  EXPECT_EQ(engine.setQueries(std::vector<float>{NAN, 0, 0}, 1).code(), ErrorCode::kNonFinite);
  EXPECT_EQ(engine.setQueries(std::vector<float>{2, 0, 0}, 1).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(engine.setQueries(std::vector<float>{}, 0).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(engine.queryCount(), 0);
}

// The replica path (tiles held elsewhere, versioned by the reader) gives S_i and S_comb bitwise
// equal to the map path over the same tiles, frame after frame; a tile that did not come again
// is not recomputed, and only the cells of tiles that came are reported changed.
TEST(SimilarityEngine, ReplicaTilesGiveTheMapPathsMapsBitwise) {
  auto map = std::move(*BeliefMap::create(config(4)));
  SimilarityEngine by_map(map.config());
  SimilarityEngine by_replica(map.config());
  std::vector<float> q = unit(4, 1);
  const auto t = unit(4, 0);
  q.insert(q.end(), t.begin(), t.end());
  ASSERT_TRUE(by_map.setQueries(q, 2).isOk());
  ASSERT_TRUE(by_replica.setQueries(q, 2).isOk());
  std::vector<MapTile> copies(static_cast<std::size_t>(map.tilesX()) * map.tilesY());
  std::vector<ReplicaTile> held;
  std::uint64_t version = 0;
  std::vector<std::uint64_t> sent(copies.size(), 0);
  const float h = std::sqrt(0.5f);
  const std::vector<std::vector<std::pair<CellIndex, std::vector<float>>>> frames = {
      {{{3, 4}, {1, 0, 0, 0}}, {{20, 30}, {h, h, 0, 0}}},
      {{{3, 4}, {0, 1, 0, 0}}},
      {{{40, 35}, {0, 0, 1, 0}}, {{17, 17}, {h, 0, h, 0}}}};
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ASSERT_TRUE(map.integrate(cells(map, frames[k])).isOk());
    for (int index : map.allocatedTiles()) {  // what the update stage publishes: changed tiles
      const MapTile& tile = *map.tileByIndex(index);
      if (sent[index] == tile.version) continue;
      sent[index] = tile.version;
      const bool first = copies[index].precision.empty();
      copies[index] = tile;
      if (first) held.push_back({&copies[index], 0});
      for (ReplicaTile& r : held) {
        if (r.tile == &copies[index]) r.version = ++version;
      }
    }
    const auto a = by_map.update(map);
    const auto b = by_replica.update(held, version);
    EXPECT_EQ(a.full_pass, b.full_pass);
    EXPECT_EQ(by_map.combined(), by_replica.combined()) << "frame " << k;
    EXPECT_EQ(by_map.intersection(), by_replica.intersection()) << "frame " << k;
    for (int i = 0; i < 2; ++i) EXPECT_EQ(by_map.similarity(i), by_replica.similarity(i));
    if (k == 1) {
      // Only the tile of (3, 4) came again: all its cells, nothing else.
      EXPECT_EQ(b.tiles_visited, 1);
      EXPECT_EQ(by_replica.lastChangedCells().size(), 16u * 16u);
      EXPECT_EQ(by_map.lastChangedCells().size(), 1u);
    }
  }
  const auto none = by_replica.update(held, version);  // nothing new
  EXPECT_EQ(none.tiles_visited, 0);
  EXPECT_TRUE(by_replica.lastChangedCells().empty());
}

}  // namespace
}  // namespace divnav
