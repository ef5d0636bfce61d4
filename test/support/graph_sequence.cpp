#include "graph_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "divnav/mapping/mapper.hpp"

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
  MapperConfig cfg;
  cfg.map = sequenceMap();
  cfg.integration = IntegrationConfig::simulation();
  Mapper mapper = std::move(*Mapper::create(cfg));
  for (int k = 0; k < frames; ++k)
    EXPECT_TRUE(mapper.integrateFrame(sequenceFrame(k).input).isOk());
  EXPECT_TRUE(mapper.setQueries(sequenceQueries(query_count), query_count).isOk());
  mapper.updateSimilarity();
  return mapper.similarity().combined();
}

}  // namespace divnav::testing
