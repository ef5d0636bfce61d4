#include "divnav/graph/tile_replica.hpp"

namespace divnav::graph {

using namespace dataflow;

TileReplica::TileReplica(const BeliefMapConfig& config) : config_(config) {
  // An invalid config (the query stage refuses one before this) holds no tiles.
  const std::size_t n = config.validate() ? static_cast<std::size_t>(config.tilesX()) *
                                                static_cast<std::size_t>(config.tilesY())
                                          : 0;
  held_.resize(n);
  position_.assign(n, -1);
  tiles_.reserve(n);
}

Status TileReplica::put(MessageRef<MapTileMsg> msg) {
  if (!msg || msg->isBatchMarker()) {
    return {ErrorCode::kInvalidArgument, "not a tile (empty or a batch marker)"};
  }
  if (Status s = checkTileShape(msg->tile, config_); !s) return s;
  const int index = msg->tile.tile_y * config_.tilesX() + msg->tile.tile_x;
  int& pos = position_[static_cast<std::size_t>(index)];
  if (pos < 0) {
    pos = static_cast<int>(tiles_.size());
    tiles_.push_back({});  // within the reserved capacity: one entry per tile at most
  }
  ++generation_;
  tiles_[static_cast<std::size_t>(pos)] = ReplicaTile{&msg->tile, generation_};
  held_[static_cast<std::size_t>(index)] = std::move(msg);  // releases the older version
  return Status::ok();
}

const MapTileMsg* TileReplica::tile(int tile_index) const noexcept {
  if (tile_index < 0 || static_cast<std::size_t>(tile_index) >= held_.size()) return nullptr;
  const auto& ref = held_[static_cast<std::size_t>(tile_index)];
  return ref ? &*ref : nullptr;
}

void TileReplica::clear() noexcept {
  for (auto& ref : held_) ref.reset();
  std::fill(position_.begin(), position_.end(), -1);
  tiles_.clear();
}

}  // namespace divnav::graph
