#include "divnav/map/exploration_layers.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

TEST(ExplorationLayers, KernelSizeAsOneMap) {
  EXPECT_EQ(navigableKernelCells(0.2, 0.1), 3);
  EXPECT_EQ(navigableKernelCells(0.32, 0.2), 1);
  EXPECT_EQ(navigableKernelCells(0.5, 0.1), 5);
}

TEST(ExplorationLayers, BinaryMapsFromHandMadeCells) {
  BeliefMapConfig c;
  c.grid = {20, 20, 0.1};
  c.feature_dim = 2;
  c.tile_size_cells = 8;
  auto map = std::move(*BeliefMap::create(c));
  CellMeasurements m;
  m.feature_dim = 2;
  // Cell A (5,5): c = 6 explored, obstacle. Cell B (12,12): c = 1 observed only.
  for (auto [cell, precision, obs] :
       {std::tuple{CellIndex{5, 5}, 6.0f, 1.0f}, std::tuple{CellIndex{12, 12}, 1.0f, 0.0f}}) {
    m.cell_index.push_back(map.grid().linear(cell));
    m.precision.push_back(precision);
    m.features.insert(m.features.end(), {1.0f, 0.0f});
    m.obstacle.push_back(obs);
    m.obstacle_weight.push_back(1.0f);
  }
  ASSERT_TRUE(map.integrate(m).isOk());
  ExplorationLayers layers;
  computeExplorationLayers(map, layers);
  auto at = [&](const std::vector<std::uint8_t>& l, int x, int y) { return l[y * 20 + x]; };
  EXPECT_EQ(at(layers.observed, 5, 5), 1);
  EXPECT_EQ(at(layers.explored, 5, 5), 1);
  EXPECT_EQ(at(layers.checked, 5, 5), 1);
  EXPECT_EQ(at(layers.observed, 12, 12), 1);
  EXPECT_EQ(at(layers.explored, 12, 12), 0);
  EXPECT_EQ(at(layers.observed, 0, 0), 0);
  EXPECT_EQ(at(layers.occupied, 5, 5), 1);
  // 3x3 dilation: the 8 neighbours of the obstacle are not navigable, the next ring is.
  EXPECT_EQ(at(layers.navigable, 5, 5), 0);
  EXPECT_EQ(at(layers.navigable, 6, 6), 0);
  EXPECT_EQ(at(layers.navigable, 4, 5), 0);
  EXPECT_EQ(at(layers.navigable, 7, 5), 1);
  EXPECT_EQ(at(layers.navigable, 0, 0), 1);  // unknown counts as navigable
  map.resetChecked();
  computeExplorationLayers(map, layers);
  EXPECT_EQ(at(layers.checked, 5, 5), 0);
  EXPECT_EQ(at(layers.explored, 5, 5), 1);
}

}  // namespace
}  // namespace divnav

namespace divnav {
namespace {

// The navigable layer's dilation (separable max filter, allocation-free) against OpenCV's dilate,
// which OneMap uses, on random occupancy: identical for every kernel size the presets give.
TEST(ExplorationLayers, DilationEqualsOpenCvDilate) {
  const int w = 67, h = 45;
  std::vector<float> occupied(static_cast<std::size_t>(w) * h);
  cv::Mat occ8(h, w, CV_8U);
  for (int i = 0; i < w * h; ++i) {
    const bool o = testing::hashUniform(static_cast<std::uint64_t>(i) + 99) > 0.8f;
    occupied[i] = o ? 1.0f : 0.0f;
    occ8.data[i] = o ? 1 : 0;
  }
  for (int k : {1, 3, 5, 7}) {
    cv::Mat ref;
    cv::dilate(occ8, ref, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    std::vector<float> out(occupied.size());
    SlidingWindowScratch scratch;
    slidingWindowExtremum(occupied.data(), w, h, k, Extremum::kMax, scratch, out.data());
    for (int i = 0; i < w * h; ++i) {
      ASSERT_EQ(out[i] > 0.0f, ref.data[i] != 0) << "k=" << k << " cell " << i;
    }
  }
}

}  // namespace
}  // namespace divnav
