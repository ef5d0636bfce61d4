#include "graph_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav::testing {

BeliefMapConfig sequenceMap() {
  BeliefMapConfig c = BeliefMapConfig::simulation();
  c.grid.size_x = 128;
  c.grid.size_y = 128;
  c.feature_dim = kSequenceDim;
  return c;
}

SyntheticFrame sequenceFrame(int k) {
  const Eigen::Matrix4d T = levelCameraPose(0.3 * k, 0.1 * k, 1.2, 0.25 * k);
  return makeWallFrame(64, 48, 2.0f + 0.2f * static_cast<float>(k % 3), T, 6, 8, kSequenceDim,
                       static_cast<std::uint32_t>(100 + k));
}

std::vector<float> sequenceQueries(int count) {
  constexpr int d = kSequenceDim;
  std::vector<float> q(static_cast<std::size_t>(count) * d);
  for (int i = 0; i < count; ++i) {
    double n2 = 0;
    for (int k = 0; k < d; ++k) {
      q[i * d + k] = hashUniform(7000 + i * d + k);
      n2 += q[i * d + k] * q[i * d + k];
    }
    for (int k = 0; k < d; ++k) q[i * d + k] /= static_cast<float>(std::sqrt(n2));
  }
  return q;
}

std::vector<float> sequenceCombined(int frames, int query_count) {
  const BeliefMapConfig cfg = sequenceMap();
  FeatureIntegrator integrator(cfg.grid, kSequenceDim, IntegrationConfig::simulation());
  BeliefMap map = std::move(*BeliefMap::create(cfg));
  CellMeasurements m;
  for (int k = 0; k < frames; ++k) {
    const auto f = sequenceFrame(k);
    EXPECT_TRUE(integrator.integrate(f.input, m).isOk());
    EXPECT_TRUE(map.integrate(m).isOk());
    if (k == 0) {
      EXPECT_TRUE(map.addFootprintBonus(m.camera_x_m, m.camera_y_m, 1.0, 10.0f).isOk());
    }
  }
  SimilarityEngine engine(cfg);
  EXPECT_TRUE(engine.setQueries(sequenceQueries(query_count), query_count).isOk());
  engine.update(map);
  return engine.combined();
}

}  // namespace divnav::testing
