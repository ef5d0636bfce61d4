#pragma once
/// @file tile_replica.hpp
/// The query stage's view of the belief map: the newest message of every tile it has received,
/// held by reference (the same message the update stage published in-process, or the one the
/// DDS bridge filled), never copied. Each accepted tile gets the replica's next version, so the
/// similarity engine recomputes exactly the tiles that came since its last update
/// (SimilarityEngine::update over ReplicaTile).
///
/// Fixed capacity: sized once for the map's tile grid; put() does not allocate. The topic's pool
/// must hold one message per tile for it (the query stage reserves that on the bus).

#include <cstdint>
#include <span>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/map_tile_msg.hpp"
#include "divnav/dataflow/message_pool.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav::graph {

class TileReplica {
 public:
  explicit TileReplica(const BeliefMapConfig& config);

  /// Keeps `msg` as its tile's newest version and releases the one held before. A tile of
  /// another shape (checkTileShape) or a batch marker is refused (kOutOfRange / kSizeMismatch /
  /// kInvalidArgument) and nothing changes.
  Status put(dataflow::MessageRef<dataflow::MapTileMsg> msg);

  /// The held tiles in the order they first arrived, with their replica versions.
  std::span<const ReplicaTile> tiles() const noexcept { return tiles_; }
  /// The newest version given (0: nothing held).
  std::uint64_t generation() const noexcept { return generation_; }
  int tileCount() const noexcept { return static_cast<int>(held_.size()); }
  /// The held message of a tile (nullptr if none has come).
  const dataflow::MapTileMsg* tile(int tile_index) const noexcept;
  void clear() noexcept;

 private:
  BeliefMapConfig config_;
  std::vector<dataflow::MessageRef<dataflow::MapTileMsg>> held_;  ///< Per tile index.
  std::vector<int> position_;       ///< Tile index -> index into tiles_, -1 if not held.
  std::vector<ReplicaTile> tiles_;  ///< Capacity: every tile.
  std::uint64_t generation_ = 0;
};

}  // namespace divnav::graph
