#include "divnav/mapping/mapper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "graph_sequence.hpp"

namespace divnav {
namespace {

std::vector<float> precisionOf(const BeliefMap& map) {
  std::vector<float> out;
  map.densePrecision(out);
  return out;
}

MapperConfig sequenceConfig() {
  MapperConfig c;
  c.map = testing::sequenceMap();
  c.integration = IntegrationConfig::simulation();
  return c;
}

// The facade does what the parts do by hand: integrator -> map (footprint bonus on the first
// frame only) -> similarity, bitwise.
TEST(Mapper, EqualsThePartsWiredByHandBitwise) {
  const MapperConfig cfg = sequenceConfig();
  Mapper mapper = std::move(*Mapper::create(cfg));
  FeatureIntegrator integrator(cfg.map.grid, cfg.map.feature_dim, cfg.integration);
  BeliefMap map = std::move(*BeliefMap::create(cfg.map));
  CellMeasurements m;
  for (int k = 0; k < 6; ++k) {
    const auto f = testing::sequenceFrame(k);
    ASSERT_TRUE(mapper.integrateFrame(f.input).isOk());
    ASSERT_TRUE(integrator.integrate(f.input, m).isOk());
    ASSERT_TRUE(map.integrate(m).isOk());
    if (k == 0) {
      ASSERT_TRUE(map.addFootprintBonus(m.camera_x_m, m.camera_y_m, 1.0, 10.0f).isOk());
    }
  }
  EXPECT_EQ(mapper.framesFused(), 6u);
  EXPECT_EQ(precisionOf(mapper.map()), precisionOf(map));
  std::vector<float> a, b;
  mapper.map().denseCheckedPrecision(a);
  map.denseCheckedPrecision(b);
  EXPECT_EQ(a, b);
  const auto q = testing::sequenceQueries(3);
  ASSERT_TRUE(mapper.setQueries(q, 3).isOk());
  EXPECT_TRUE(mapper.updateSimilarity().full_pass);
  SimilarityEngine engine(cfg.map);
  ASSERT_TRUE(engine.setQueries(q, 3).isOk());
  engine.update(map);
  EXPECT_EQ(mapper.similarity().combined(), engine.combined());
  // A new query empties the searched map C and keeps the rest.
  mapper.resetChecked();
  mapper.map().denseCheckedPrecision(a);
  for (float v : a) ASSERT_EQ(v, 0.0f);
  EXPECT_EQ(precisionOf(mapper.map()), precisionOf(map));
}

TEST(Mapper, WithoutTheFootprintBonusTheFirstFrameIsAnyFrame) {
  MapperConfig cfg = sequenceConfig();
  cfg.footprint_bonus = 0.0f;
  Mapper mapper = std::move(*Mapper::create(cfg));
  ASSERT_TRUE(mapper.integrateFrame(testing::sequenceFrame(0).input).isOk());
  BeliefMap map = std::move(*BeliefMap::create(cfg.map));
  ASSERT_TRUE(map.integrate(mapper.lastMeasurements()).isOk());
  EXPECT_EQ(precisionOf(mapper.map()), precisionOf(map));
}

TEST(Mapper, ABadFrameOrConfigIsRefusedAndChangesNothing) {
  MapperConfig bad = sequenceConfig();
  bad.alpha = 1.5f;
  EXPECT_EQ(Mapper::create(bad).status().code(), ErrorCode::kInvalidArgument);
  bad = sequenceConfig();
  bad.map.feature_dim = 0;
  EXPECT_EQ(Mapper::create(bad).status().code(), ErrorCode::kInvalidArgument);

  Mapper mapper = std::move(*Mapper::create(sequenceConfig()));
  ASSERT_TRUE(mapper.integrateFrame(testing::sequenceFrame(0).input).isOk());
  const std::uint64_t generation = mapper.map().generation();
  auto f = testing::sequenceFrame(1);
  f.input.T_W_C(0, 3) = std::numeric_limits<double>::quiet_NaN();  // a bad pose
  EXPECT_FALSE(mapper.integrateFrame(f.input).isOk());
  CellMeasurements wrong = mapper.lastMeasurements();
  wrong.feature_dim += 1;  // measurements made for another map
  EXPECT_FALSE(mapper.fuse(wrong).isOk());
  EXPECT_EQ(mapper.map().generation(), generation);
  EXPECT_EQ(mapper.framesFused(), 1u);
}

}  // namespace
}  // namespace divnav
