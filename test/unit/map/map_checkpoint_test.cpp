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

/// Commits every allocated tile of `map` as batch `batch` with `meta`.
Status saveAll(const BeliefMap& map, const std::string& dir, const CheckpointMeta& meta,
               std::uint64_t batch = 1) {
  auto store = CheckpointStore::open(dir, map.config());
  if (!store) return store.status();
  for (int index : map.allocatedTiles()) {
    if (Status s = store->writeTile(*map.tileByIndex(index), batch); !s) return s;
  }
  return store->commit(meta, map.generation());
}

void expectEqualMaps(const BeliefMap& a, const BeliefMap& b) {
  std::vector<float> va, vb;
  a.densePrecision(va);
  b.densePrecision(vb);
  EXPECT_EQ(va, vb);
  a.denseObstacle(va);
  b.denseObstacle(vb);
  EXPECT_EQ(va, vb);
  std::vector<float> fa(a.featureDim()), fb(b.featureDim());
  for (int i = 0; i < a.grid().cellCount(); ++i) {
    a.feature(a.grid().fromLinear(i), fa);
    b.feature(b.grid().fromLinear(i), fb);
    ASSERT_EQ(fa, fb) << "cell " << i;
  }
}

int filesIn(const std::string& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

TEST(MapCheckpoint, RoundTripIsExact) {
  for (auto storage : {FeatureStorage::kFloat32, FeatureStorage::kFloat16}) {
    const BeliefMap map = filledMap(storage);
    const std::string dir = tempPath("rt");
    std::filesystem::remove_all(dir);
    ASSERT_TRUE(saveAll(map, dir, {}).isOk());
    EXPECT_TRUE(CheckpointStore::exists(dir));
    auto loaded = std::move(*BeliefMap::create(map.config()));
    ASSERT_TRUE(CheckpointStore::load(dir, loaded).isOk());
    expectEqualMaps(map, loaded);
    EXPECT_EQ(loaded.allocatedTiles().size(), map.allocatedTiles().size());
    EXPECT_GE(loaded.generation(), map.generation());
    std::filesystem::remove_all(dir);
  }
}

TEST(MapCheckpoint, StreamPositionIsCommittedWithTheMap) {
  const BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const std::string dir = tempPath("meta");
  std::filesystem::remove_all(dir);
  CheckpointMeta meta;
  meta.last_source_seq = 41;
  meta.map_epoch = 3;
  meta.query_id = 7;
  meta.batch_id = 12;
  meta.last_source_stamp_ns = 123456789012345;
  ASSERT_TRUE(saveAll(map, dir, meta).isOk());
  auto loaded = std::move(*BeliefMap::create(map.config()));
  CheckpointMeta read;
  ASSERT_TRUE(CheckpointStore::load(dir, loaded, &read).isOk());
  EXPECT_EQ(read.last_source_seq, 41u);
  EXPECT_EQ(read.map_epoch, 3u);
  EXPECT_EQ(read.query_id, 7u);
  EXPECT_EQ(read.batch_id, 12u);
  EXPECT_EQ(read.last_source_stamp_ns, 123456789012345);
  std::filesystem::remove_all(dir);
}

TEST(MapCheckpoint, WrittenTilesCountOnlyOnceCommittedAndSupersededFilesGo) {
  BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const BeliefMap first = filledMap(FeatureStorage::kFloat32);
  const std::string dir = tempPath("inc");
  std::filesystem::remove_all(dir);
  auto store = std::move(*CheckpointStore::open(dir, map.config()));
  for (int index : map.allocatedTiles()) {
    ASSERT_TRUE(store.writeTile(*map.tileByIndex(index), 1).isOk());
  }
  ASSERT_TRUE(store.commit({1, 0, 0, 1}, map.generation()).isOk());
  const int tiles_before = static_cast<int>(map.allocatedTiles().size());
  EXPECT_EQ(filesIn(dir), tiles_before + 1);  // a file per tile and the index
  // More measurements change some tiles; their new versions are written twice (batches 2 and
  // 3) but not committed: a crash now must load the first map.
  CellMeasurements m;
  m.feature_dim = 5;
  for (int i = 0; i < 10; ++i) {
    m.cell_index.push_back(i * 131 % (64 * 48));
    m.precision.push_back(1.0f);
    for (int k = 0; k < 5; ++k) m.features.push_back(testing::hashUniform(500 + i * 5 + k));
    m.obstacle.push_back(0.0f);
    m.obstacle_weight.push_back(0.5f);
  }
  ASSERT_TRUE(map.integrate(m).isOk());
  for (std::uint64_t batch : {2u, 3u}) {
    for (int index : map.allocatedTiles()) {
      ASSERT_TRUE(store.writeTile(*map.tileByIndex(index), batch).isOk());
    }
  }
  {
    auto loaded = std::move(*BeliefMap::create(map.config()));
    CheckpointMeta read;
    ASSERT_TRUE(CheckpointStore::load(dir, loaded, &read).isOk());
    EXPECT_EQ(read.last_source_seq, 1u);
    expectEqualMaps(first, loaded);
  }
  // The committed versions stay until a commit supersedes them; of the two uncommitted versions
  // only the newer is kept.
  const int tiles_after = static_cast<int>(map.allocatedTiles().size());
  EXPECT_EQ(filesIn(dir), tiles_before + tiles_after + 1);
  ASSERT_TRUE(store.commit({2, 0, 0, 3}, map.generation()).isOk());
  auto loaded = std::move(*BeliefMap::create(map.config()));
  ASSERT_TRUE(CheckpointStore::load(dir, loaded).isOk());
  expectEqualMaps(map, loaded);
  EXPECT_EQ(filesIn(dir), static_cast<int>(map.allocatedTiles().size()) + 1);
  std::filesystem::remove_all(dir);
}

TEST(MapCheckpoint, CorruptOrMismatchedFilesLeaveTheMapUnchanged) {
  const BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const std::string dir = tempPath("bad");
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(saveAll(map, dir, {}).isOk());
  auto target = filledMap(FeatureStorage::kFloat32);
  ASSERT_TRUE(target.addFootprintBonus(0, 0, 0.5, 3.0f).isOk());
  std::vector<float> before;
  target.densePrecision(before);

  // Flip one byte in the payload of a tile file.
  std::string tile_file;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".tile") tile_file = e.path().string();
  }
  ASSERT_FALSE(tile_file.empty());
  {
    std::fstream f(tile_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(60);
    f.put('\x7f');
  }
  EXPECT_EQ(CheckpointStore::load(dir, target).code(), ErrorCode::kParse);
  EXPECT_EQ(CheckpointStore::load(dir + ".missing", target).code(), ErrorCode::kIo);
  // Another configuration.
  BeliefMapConfig other = map.config();
  other.feature_dim = 6;
  auto wrong = std::move(*BeliefMap::create(other));
  EXPECT_EQ(CheckpointStore::load(dir, wrong).code(), ErrorCode::kSizeMismatch);
  EXPECT_EQ(CheckpointStore::open(dir, other).status().code(), ErrorCode::kSizeMismatch);

  std::vector<float> after;
  target.densePrecision(after);
  EXPECT_EQ(before, after);
  std::filesystem::remove_all(dir);
}

TEST(MapCheckpoint, AFolderThatCannotBeWrittenIsAnErrorNotACrash) {
  const BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const std::string dir = tempPath("gone");
  std::filesystem::remove_all(dir);
  auto store = std::move(*CheckpointStore::open(dir, map.config()));
  // The folder is replaced by a file (root ignores permission bits, so a read-only folder would
  // not stop this test's writes).
  std::filesystem::remove_all(dir);
  std::ofstream(dir) << "not a folder";
  const MapTile& t = *map.tileByIndex(map.allocatedTiles().front());
  EXPECT_EQ(store.writeTile(t, 1).code(), ErrorCode::kIo);
  EXPECT_EQ(store.commit({}, 0).code(), ErrorCode::kIo);
  EXPECT_EQ(CheckpointStore::open(dir, map.config()).status().code(), ErrorCode::kIo);
  std::filesystem::remove(dir);
}

TEST(MapCheckpoint, AFolderThatCannotBeMadeYetIsMadeByTheFirstWriteThatCan) {
  const BeliefMap map = filledMap(FeatureStorage::kFloat32);
  const std::string parent = tempPath("later");
  const std::string dir = parent + "/ckpt";
  std::filesystem::remove_all(parent);
  // The parent is a file, so the folder cannot be made (as on a read-only file system; root
  // ignores permission bits). The store still opens and says why.
  std::ofstream(parent) << "not a folder";
  auto store = CheckpointStore::open(dir, map.config());
  ASSERT_TRUE(store.hasValue()) << store.status().toString();
  EXPECT_NE(store->folderError().find("cannot create the checkpoint folder"), std::string::npos);
  const MapTile& t = *map.tileByIndex(map.allocatedTiles().front());
  EXPECT_EQ(store->writeTile(t, 1).code(), ErrorCode::kIo);
  EXPECT_EQ(store->commit({}, 0).code(), ErrorCode::kIo);
  EXPECT_FALSE(CheckpointStore::exists(dir));
  // The file system is fixed: the next writes make the folder and the checkpoint is whole.
  std::filesystem::remove(parent);
  std::filesystem::create_directories(parent);
  for (int index : map.allocatedTiles()) {
    ASSERT_TRUE(store->writeTile(*map.tileByIndex(index), 2).isOk());
  }
  ASSERT_TRUE(store->commit({}, map.generation()).isOk());
  EXPECT_TRUE(store->folderError().empty());
  auto loaded = std::move(*BeliefMap::create(map.config()));
  ASSERT_TRUE(CheckpointStore::load(dir, loaded).isOk());
  expectEqualMaps(map, loaded);
  std::filesystem::remove_all(parent);
}

}  // namespace
}  // namespace divnav
