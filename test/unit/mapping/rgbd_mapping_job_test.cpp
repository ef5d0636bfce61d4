#include "divnav/mapping/rgbd_mapping_job.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "divnav/io/map_layer_image.hpp"

namespace divnav {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* format;
  const char* folder;
};

class RgbdMappingJobTest : public ::testing::TestWithParam<Case> {};

TEST_P(RgbdMappingJobTest, BuildsTheLayersFromRealFrames) {
  const Case c = GetParam();
  RgbdMappingJobOptions options;
  options.format = c.format;
  options.dir = fs::path(DIVNAV_SHARED_DIR) / "data/rgbd" / c.folder;
  options.out = fs::temp_directory_path() /
                ("divnav_map_rgbd_" + std::string(c.format) + "_" + std::to_string(::getpid()));
  options.feature_dim = 64;  // the stand-in encoder's size does not change the geometry
  auto summary = runRgbdMappingJob(options);
  ASSERT_TRUE(summary.hasValue()) << summary.status().toString();
  EXPECT_EQ(summary->frames_total, 5);
  EXPECT_EQ(summary->frames_accepted, 5);
  EXPECT_EQ(summary->frames_rejected, 0);
  // A room seen from a few poses: some square metres observed, some obstacles, a bounded footprint.
  EXPECT_GT(summary->observed_cells, 200);
  EXPECT_LT(summary->observed_cells, 20000);
  EXPECT_GT(summary->occupied_cells, 20);
  EXPECT_LT(summary->occupied_cells, summary->observed_cells);

  for (const char* name : {"precision.tiff", "obstacle.tiff", "observed.png", "explored.png",
                           "navigable.png", "map.png", "summary.json"}) {
    EXPECT_TRUE(fs::exists(options.out / name)) << name;
  }
  // The files agree with the summary.
  auto precision = io::readFloatGridTiff(options.out / "precision.tiff");
  ASSERT_TRUE(precision.hasValue());
  EXPECT_EQ(precision->size_x, 600);
  EXPECT_EQ(precision->size_y, 600);
  std::int64_t observed = 0;
  for (float v : precision->values) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.0f);
    observed += v > 0.0f;
  }
  EXPECT_EQ(observed, summary->observed_cells);
  auto obstacle = io::readFloatGridTiff(options.out / "obstacle.tiff");
  ASSERT_TRUE(obstacle.hasValue());
  std::int64_t occupied = 0;
  for (float v : obstacle->values) occupied += v > 0.4f;
  EXPECT_EQ(occupied, summary->occupied_cells);
  auto observed_mask = io::readMaskPng(options.out / "observed.png");
  ASSERT_TRUE(observed_mask.hasValue());
  for (std::size_t i = 0; i < observed_mask->values.size(); ++i) {
    ASSERT_EQ(observed_mask->values[i], precision->values[i] > 0.0f ? 1 : 0);
  }
  std::ifstream js(options.out / "summary.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_DOUBLE_EQ(j["cell_size_m"].get<double>(), 0.1);
  EXPECT_EQ(j["frames"]["accepted"].get<int>(), 5);
  EXPECT_EQ(j["cells"]["observed"].get<std::int64_t>(), summary->observed_cells);
  EXPECT_EQ(j["cells"]["occupied"].get<std::int64_t>(), summary->occupied_cells);
  fs::remove_all(options.out);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RgbdMappingJobTest,
                         ::testing::Values(Case{"slambook2", "slambook2_dining"},
                                           Case{"open3d", "iclnuim_livingroom"}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.format);
                         });

TEST(RgbdMappingJob, ReportsAMissingFolder) {
  RgbdMappingJobOptions options;
  options.dir = "/nonexistent/folder";
  options.out = fs::temp_directory_path() / "divnav_map_rgbd_missing";
  auto summary = runRgbdMappingJob(options);
  EXPECT_FALSE(summary.hasValue());
  EXPECT_FALSE(summary.status().message().empty());
}

}  // namespace
}  // namespace divnav
