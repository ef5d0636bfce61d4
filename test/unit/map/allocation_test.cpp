// Steady-state allocation check: after warm-up, integrating a frame, fusing it into a map whose
// tiles exist, and the incremental similarity update must not call malloc. Counts every malloc in
// the process (test/support/malloc_counter: interposes glibc's malloc, so excluded from sanitizer
// builds: label nosan).
#include <gtest/gtest.h>

#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/query/similarity_engine.hpp"
#include "malloc_counter.hpp"
#include "synthetic_frames.hpp"

namespace divnav {
namespace {

using testing::CountAllocations;

TEST(SteadyState, IntegrateFuseAndQueryDoNotAllocate) {
  const int dim = 64;
  auto frame = testing::makeWallFrame(160, 120, 2.5f, testing::levelCameraPose(0, 0, 0.9, 0.3), 8,
                                      8, dim, 3);
  for (std::size_t i = 0; i < frame.depth_m.size(); ++i)
    frame.depth_m[i] = 2.0f + 0.5f * testing::hashUniform(i);
  BeliefMapConfig mc;
  mc.feature_dim = dim;
  auto map = std::move(*BeliefMap::create(mc));
  FeatureIntegrator integrator(mc.grid, dim, IntegrationConfig::simulation());
  SimilarityEngine engine(mc);
  std::vector<float> q(2 * dim, 0.0f);
  q[0] = 1.0f;
  q[dim + 1] = 1.0f;
  ASSERT_TRUE(engine.setQueries(q, 2).isOk());
  CellMeasurements m;
  ExplorationLayers layers;
  // Warm-up: sizes every buffer and allocates the tiles this view touches.
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
    ASSERT_TRUE(map.integrate(m).isOk());
    engine.update(map);
  }
  long integrate_allocs = 0, fuse_allocs = 0, query_allocs = 0;
  for (int i = 0; i < 3; ++i) {
    {
      CountAllocations c;
      ASSERT_TRUE(integrator.integrate(frame.input, m).isOk());
      integrate_allocs += c.count();
    }
    {
      CountAllocations c;
      ASSERT_TRUE(map.integrate(m).isOk());
      fuse_allocs += c.count();
    }
    {
      CountAllocations c;
      engine.update(map);
      query_allocs += c.count();
    }
  }
  EXPECT_GT(m.size(), 50u);
  EXPECT_EQ(integrate_allocs, 0);
  EXPECT_EQ(fuse_allocs, 0);
  EXPECT_EQ(query_allocs, 0);
  // The counter works: a plain vector allocation is seen.
  CountAllocations c;
  std::vector<int>* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(c.count(), 2);
}

}  // namespace
}  // namespace divnav
