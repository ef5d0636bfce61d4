// SIMULATION ONLY: issue 4's acceptance test on the real belief map: simulated frames of a
// hand-made room, encoded by the simulated encoder and integrated by divnav_map, make S_comb for
// Q = {remote, table} peak at the remote on the table, not at the remote on the sofa.
#include <gtest/gtest.h>

#include <cmath>

#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/query/similarity_engine.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/sim_vision_language_encoder.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

struct PeakResult {
  double dist_table_remote_m = 0.0;
  double dist_sofa_remote_m = 0.0;
};

/// Builds the map from a sweep of views and returns where the S_comb peak lies.
PeakResult peakOfCombinedScore(const std::vector<std::string>& queries) {
  const Scene scene = testing::makeTwoRemotesRoom();  // remote 6 on the table, remote 7 on the sofa
  auto renderer = Renderer::create(scene, RendererConfig{});
  EXPECT_TRUE(renderer.hasValue());
  auto encoder = SimVisionLanguageEncoder::create(scene, SimEncoderConfig{});
  EXPECT_TRUE(encoder.hasValue());
  const BeliefMapConfig map_config = BeliefMapConfig::simulation();
  auto map = BeliefMap::create(map_config);
  EXPECT_TRUE(map.hasValue()) << map.status().toString();
  FeatureIntegrator integrator(map_config.grid, encoder->dim(), IntegrationConfig::simulation());
  SimFrame frame;
  PatchGrid grid;
  CellMeasurements m;
  // Walk along the room's south and north sides looking at the midpoint between the remotes.
  for (const double y : {0.6, 3.4}) {
    for (double x = 0.6; x <= 5.4; x += 0.4) {
      const double yaw = std::atan2(2.0 - y, 3.1 - x);
      const Eigen::Matrix4d T = cameraPose({x, y, yaw}, AgentConfig{});
      EXPECT_TRUE(renderer->render(T, frame).isOk());
      EXPECT_TRUE(encoder->encode(frame.encoderInput(), grid).isOk());
      const FrameInput in{frame.depthView(), frame.intrinsics, T, grid.view()};
      const Status s = integrator.integrate(in, m);
      EXPECT_TRUE(s.isOk()) << s.toString();
      EXPECT_TRUE(map->integrate(m).isOk());
    }
  }
  std::vector<float> q(queries.size() * static_cast<std::size_t>(encoder->dim()));
  for (std::size_t i = 0; i < queries.size(); ++i) {
    EXPECT_TRUE(encoder
                    ->encode(queries[i], std::span<float>(q.data() + i * encoder->dim(),
                                                          static_cast<std::size_t>(encoder->dim())))
                    .isOk());
  }
  SimilarityEngine engine(map_config);
  EXPECT_TRUE(engine.setQueries(q, static_cast<int>(queries.size())).isOk());
  engine.update(*map);
  const auto& comb = engine.combined();
  std::size_t best = 0;
  for (std::size_t c = 0; c < comb.size(); ++c) {
    if (comb[c] > comb[best]) best = c;
  }
  const CellIndex cell = map_config.grid.fromLinear(static_cast<std::int32_t>(best));
  const Eigen::Vector3d p(map_config.grid.centerX(cell.ix), map_config.grid.centerY(cell.iy), 0.0);
  const auto flat = [](Box b) {
    b.min_m.z() = 0.0;
    b.max_m.z() = 0.0;
    return b;
  };
  return {flat(scene.instances[5].bounds).distanceTo(p),
          flat(scene.instances[6].bounds).distanceTo(p)};
}

TEST(SimMapCombinedScore, PeaksAtTheRemoteOnTheTable) {
  const PeakResult r = peakOfCombinedScore({"remote", "table"});
  EXPECT_LT(r.dist_table_remote_m, 0.3);
  EXPECT_GT(r.dist_sofa_remote_m, 1.5);
}

TEST(SimMapCombinedScore, RemoteOnTheSofaWithTheSofaQuery) {
  const PeakResult r = peakOfCombinedScore({"remote", "sofa"});
  EXPECT_LT(r.dist_sofa_remote_m, 0.3);
  EXPECT_GT(r.dist_table_remote_m, 1.5);
}

}  // namespace
}  // namespace divnav::sim
