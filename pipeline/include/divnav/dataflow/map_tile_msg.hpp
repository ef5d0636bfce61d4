#pragma once
/// @file map_tile_msg.hpp
/// One changed tile of the belief map (update -> query), a keyed state: key = tile index.
///
/// Batches: every update tick that fuses a frame publishes its changed tiles as one batch
/// (batch_id, batch_size = the tiles in it), so a reader released by input knows when it holds
/// the whole frame (the tiles of one batch may arrive in any order over DDS). A frame that
/// changed no tile is announced by a batch marker: tile_index kBatchMarker, batch_size 0, no
/// tile data.

#include <cstdint>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/map/map_tile.hpp"

namespace divnav::dataflow {

struct MapTileMsg {
  static constexpr int kBatchMarker = -1;

  MsgHeader header;    ///< The measurement that last changed the tile.
  int tile_index = 0;  ///< tile_y * tiles_x + tile_x; kBatchMarker for an empty batch.
  int grid_size_x = 0;
  int grid_size_y = 0;
  double cell_size_m = 0.0;
  int feature_dim = 0;
  std::uint64_t map_epoch = 0;
  MapTile tile;                ///< tile.version = the map generation of its last change.
  std::uint64_t batch_id = 0;  ///< +1 per published batch (0: not part of a batch).
  int batch_size = 0;          ///< Tiles in the batch (0 with the marker).

  bool isBatchMarker() const noexcept { return tile_index == kBatchMarker; }
};

}  // namespace divnav::dataflow
