#include "divnav/map/map_checkpoint.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "synthetic_frames.hpp"

namespace divnav {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("divnav_ckpt_" + std::to_string(::getpid()) + name))
      .string();
}

BeliefMap filledMap(FeatureStorage storage) {
  BeliefMapConfig c;
  c.grid = {64, 48, 0.1};
  c.feature_dim = 5;
  c.tile_size_cells = 8;
  c.storage = storage;
  auto map = std::move(*BeliefMap::create(c));
  CellMeasurements m;
  m.feature_dim = 5;
  for (int i = 0; i < 30; ++i) {
    m.cell_index.push_back(i * 97 % (64 * 48));
    m.precision.push_back(0.1f * (i + 1));
    for (int k = 0; k < 5; ++k) m.features.push_back(testing::hashUniform(i * 5 + k));
    m.obstacle.push_back(i % 2);
    m.obstacle_weight.push_back(0.5f);
  }
  EXPECT_TRUE(map.integrate(m).isOk());
  return map;
}

TEST(MapCheckpoint, RoundTripIsExact) {
  for (auto storage : {FeatureStorage::kFloat32, FeatureStorage::kFloat16}) {
    const BeliefMap map = filledMap(storage);
    const std::string path = tempPath("rt");
    ASSERT_TRUE(saveMapCheckpoint(map, path).isOk());
    auto loaded = std::move(*BeliefMap::create(map.config()));
    ASSERT_TRUE(loadMapCheckpoint(path, loaded).isOk());
    std::vector<float> a, b;
    map.densePrecision(a);
    loaded.densePrecision(b);
    EXPECT_EQ(a, b);
    map.denseObstacle(a);
    loaded.denseObstacle(b);
    EXPECT_EQ(a, b);
    std::vector<float> fa(5), fb(5);
    for (int i = 0; i < 64 * 48; ++i) {
      map.feature(map.grid().fromLinear(i), fa);
      loaded.feature(loaded.grid().fromLinear(i), fb);
      ASSERT_EQ(fa, fb);
    }
    EXPECT_GE(loaded.generation(), map.generation());
    std::filesystem::remove(path);
  }
}

TEST(MapCheckpoint, StreamPositionIsSavedWithTheMap) {
  const BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const std::string path = tempPath("meta");
  CheckpointMeta meta;
  meta.last_source_seq = 41;
  meta.map_epoch = 3;
  meta.query_id = 7;
  ASSERT_TRUE(saveMapCheckpoint(map, path, meta).isOk());
  auto loaded = std::move(*BeliefMap::create(map.config()));
  CheckpointMeta read;
  ASSERT_TRUE(loadMapCheckpoint(path, loaded, &read).isOk());
  EXPECT_EQ(read.last_source_seq, 41u);
  EXPECT_EQ(read.map_epoch, 3u);
  EXPECT_EQ(read.query_id, 7u);
  std::filesystem::remove(path);
}

TEST(MapCheckpoint, CorruptOrMismatchedFilesLeaveTheMapUnchanged) {
  const BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const std::string path = tempPath("bad");
  ASSERT_TRUE(saveMapCheckpoint(map, path).isOk());
  auto target = filledMap(FeatureStorage::kFloat32);
  ASSERT_TRUE(target.addFootprintBonus(0, 0, 0.5, 3.0f).isOk());
  std::vector<float> before;
  target.densePrecision(before);

  // Flip one byte in the payload.
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  EXPECT_EQ(loadMapCheckpoint(path, target).code(), ErrorCode::kParse);
  EXPECT_EQ(loadMapCheckpoint(path + ".missing", target).code(), ErrorCode::kIo);
  // Another configuration.
  BeliefMapConfig other = map.config();
  other.feature_dim = 6;
  auto wrong = std::move(*BeliefMap::create(other));
  ASSERT_TRUE(saveMapCheckpoint(wrong, path).isOk());
  EXPECT_EQ(loadMapCheckpoint(path, target).code(), ErrorCode::kSizeMismatch);

  std::vector<float> after;
  target.densePrecision(after);
  EXPECT_EQ(before, after);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace divnav
