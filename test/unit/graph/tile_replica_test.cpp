#include "divnav/graph/tile_replica.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/topics.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

BeliefMapConfig smallConfig() {
  BeliefMapConfig c;
  c.grid = {40, 20, 0.1};  // 3 x 2 tiles of 16 x 16
  c.feature_dim = 2;
  return c;
}

/// A tile stream on an in-process bus: what the update stage publishes and the query takes.
struct Stream {
  Stream() {
    out = *bus.advertise<MapTileMsg>(topics::kMapTiles.name, topics::kMapTiles.kind, "test", 32);
    in = *bus.subscribe<MapTileMsg>(topics::kMapTiles.name, topics::kMapTiles.kind,
                                    Delivery::kQueue);
    bus.freeze();
  }
  MessageRef<MapTileMsg> send(int tx, int ty, float precision, std::size_t cells = 256) {
    Loan<MapTileMsg> loan = out.loan();
    if (!loan) throw std::runtime_error("pool exhausted");
    MapTileMsg& m = *loan;
    m.tile_index = ty * 3 + tx;
    m.tile.tile_x = tx;
    m.tile.tile_y = ty;
    m.tile.precision.assign(cells, precision);
    m.tile.checked_precision.assign(cells, 0.0f);
    m.tile.obstacle.assign(cells, 0.0f);
    m.tile.cell_version.assign(cells, 1);
    m.tile.features_f32.assign(cells * 2, 0.5f);
    out.publish(std::move(loan));
    return in.take();
  }
  Bus bus;
  Publisher<MapTileMsg> out;
  Subscription<MapTileMsg> in;
};

TEST(TileReplica, HoldsTheNewestMessageOfEachTileWithoutCopying) {
  Stream s;
  TileReplica replica(smallConfig());
  EXPECT_EQ(replica.tileCount(), 6);
  auto a = s.send(1, 0, 1.0f);
  const MapTileMsg* a_msg = &*a;
  ASSERT_TRUE(replica.put(std::move(a)).isOk());
  ASSERT_TRUE(replica.put(s.send(2, 1, 2.0f)).isOk());
  ASSERT_EQ(replica.tiles().size(), 2u);
  EXPECT_EQ(replica.tiles()[0].tile, &a_msg->tile);  // the message's own tile: no copy
  EXPECT_EQ(replica.tiles()[0].version, 1u);
  EXPECT_EQ(replica.tiles()[1].version, 2u);
  EXPECT_EQ(replica.tile(1), a_msg);
  // A newer version of tile 1 replaces the held one in place and gets the next version.
  ASSERT_TRUE(replica.put(s.send(1, 0, 3.0f)).isOk());
  ASSERT_EQ(replica.tiles().size(), 2u);
  EXPECT_EQ(replica.tiles()[0].version, 3u);
  EXPECT_EQ(replica.tiles()[0].tile->precision[0], 3.0f);
  EXPECT_EQ(replica.generation(), 3u);
  EXPECT_EQ(replica.tile(0), nullptr);
  replica.clear();
  EXPECT_TRUE(replica.tiles().empty());
  EXPECT_EQ(replica.tile(1), nullptr);
}

TEST(TileReplica, ABadTileIsRefusedAndChangesNothing) {
  Stream s;
  TileReplica replica(smallConfig());
  ASSERT_TRUE(replica.put(s.send(0, 0, 1.0f)).isOk());
  EXPECT_EQ(replica.put(s.send(3, 0, 1.0f)).code(), ErrorCode::kOutOfRange);  // outside the grid
  EXPECT_EQ(replica.put(s.send(1, 1, 1.0f, 100)).code(), ErrorCode::kSizeMismatch);
  EXPECT_EQ(replica.put(MessageRef<MapTileMsg>{}).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(replica.tiles().size(), 1u);
  EXPECT_EQ(replica.generation(), 1u);
  EXPECT_EQ(replica.tiles()[0].tile->precision[0], 1.0f);
}

// The replica holds its messages across ticks: the pool must have room for them and a whole
// map in flight, whoever publishes the topic (Bus::reserve).
TEST(TileReplica, ReservingRaisesTheTopicsPool) {
  Bus bus;
  ASSERT_TRUE(bus.reserve<MapTileMsg>(topics::kMapTiles, 500).isOk());
  auto out = bus.advertise<MapTileMsg>(topics::kMapTiles.name, topics::kMapTiles.kind, "x", 64);
  ASSERT_TRUE(out);
  const auto* topic = bus.topic<MapTileMsg>(topics::kMapTiles.name);
  ASSERT_NE(topic, nullptr);
  EXPECT_EQ(topic->maxSlots(), 500u);
  bus.freeze();
  EXPECT_FALSE(bus.reserve<MapTileMsg>(topics::kMapTiles, 600).isOk());  // set-up only
}

}  // namespace
}  // namespace divnav::graph
