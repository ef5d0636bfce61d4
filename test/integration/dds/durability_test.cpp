// TRANSIENT_LOCAL keyed map tiles: a reader that joins late gets the latest sample of every tile.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "dds_test_support.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/writer.hpp"

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::testTopicName;
using testing::waitFor;

/// A small tile: per-cell precision = version (checks which version arrived), 4-d f32 features.
void fillTile(Sample<divnav_msg_MapTile>& msg, std::vector<float>& storage, std::uint32_t index,
              std::uint64_t version) {
  storage.assign(256 * 3 + 256 * 4, static_cast<float>(version));
  msg->tile_index = index;
  msg->tile_row = index / 38;
  msg->tile_col = index % 38;
  msg->grid = divnav_msg_GridInfo{600, 600, 0.1f, -30.0f, -30.0f};
  msg->version = version;
  msg->feature_dim = 4;
  lend(msg->precision, storage.data(), 256);
  lend(msg->checked_precision, storage.data() + 256, 256);
  lend(msg->obstacle, storage.data() + 512, 256);
  msg->feature_encoding = divnav_msg_FEATURE_F32;
  lend(msg->features_f32, storage.data() + 768, 256 * 4);
}

TEST(Durability, LateJoinerGetsTheLatestTileOfEveryKey) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  const QosBuilder qos = durableStateQos();
  auto topic = Topic<divnav_msg_MapTile>::create(domain->participant, testTopicName("tiles"));
  ASSERT_TRUE(topic) << topic.status().toString();
  auto writer = Writer<divnav_msg_MapTile>::create(domain->participant, *topic, qos.get());
  ASSERT_TRUE(writer) << writer.status().toString();
  constexpr std::uint32_t kTiles = 10;
  for (std::uint64_t version = 1; version <= 3; ++version) {
    for (std::uint32_t tile = 0; tile < kTiles; ++tile) {
      // Tile 7 stops at version 2: the late joiner must get 2 for it, 3 for the others.
      if (tile == 7 && version == 3) continue;
      Sample<divnav_msg_MapTile> msg;
      std::vector<float> storage;
      fillTile(msg, storage, tile, version);
      ASSERT_TRUE(writer->write(msg.get()));
    }
  }
  // The reader is created only now.
  auto reader = Reader<divnav_msg_MapTile>::create(domain->participant, *topic, qos.get());
  ASSERT_TRUE(reader) << reader.status().toString();
  std::map<std::uint32_t, std::vector<std::uint64_t>> versions;
  std::size_t received = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        auto loan = reader->takeLoaned();
        if (loan) {
          for (std::size_t i = 0; i < loan->size(); ++i) {
            if (!loan->validData(i)) continue;
            const auto& t = (*loan)[i];
            versions[t.tile_index].push_back(t.version);
            EXPECT_EQ(t.precision._buffer[255], static_cast<float>(t.version));
            ++received;
          }
        }
        return received >= kTiles;
      },
      5000));
  // Give any extra (stale) samples a moment to show up: there must be none.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto extra = reader->takeLoaned();
  ASSERT_TRUE(extra);
  EXPECT_EQ(extra->size(), 0u);
  ASSERT_EQ(versions.size(), kTiles);
  for (const auto& [tile, v] : versions) {
    ASSERT_EQ(v.size(), 1u) << "tile " << tile;
    EXPECT_EQ(v[0], tile == 7 ? 2u : 3u) << "tile " << tile;
  }
}

TEST(Durability, VolatileReaderOfDurableWriterGetsNoHistory) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto topic = Topic<divnav_msg_MapTile>::create(domain->participant, testTopicName("tiles"));
  ASSERT_TRUE(topic);
  auto writer =
      Writer<divnav_msg_MapTile>::create(domain->participant, *topic, durableStateQos().get());
  ASSERT_TRUE(writer);
  Sample<divnav_msg_MapTile> msg;
  std::vector<float> storage;
  fillTile(msg, storage, 1, 1);
  ASSERT_TRUE(writer->write(msg.get()));
  QosBuilder volatile_qos;
  volatile_qos.reliable().keepLast(1).volatileDurability();
  auto reader = Reader<divnav_msg_MapTile>::create(domain->participant, *topic, volatile_qos.get());
  ASSERT_TRUE(reader);
  ASSERT_TRUE(waitFor(
      [&] {
        auto m = reader->subscriptionMatched();
        return m && m->current_count == 1;
      },
      5000));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto loan = reader->takeLoaned();
  ASSERT_TRUE(loan);
  EXPECT_EQ(loan->size(), 0u);  // durability is what makes the late joiner work, not luck
}

}  // namespace
}  // namespace divnav::dds
