#pragma once
/// @file map_tile_msg.hpp
/// One changed tile of the belief map (update -> query), a keyed state: key = tile index.

#include <cstdint>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/map/map_tile.hpp"

namespace divnav::dataflow {

struct MapTileMsg {
  MsgHeader header;    ///< The measurement that last changed the tile.
  int tile_index = 0;  ///< tile_y * tiles_x + tile_x.
  int grid_size_x = 0;
  int grid_size_y = 0;
  double cell_size_m = 0.0;
  int feature_dim = 0;
  std::uint64_t map_epoch = 0;
  MapTile tile;  ///< tile.version = the map generation of its last change.
};

}  // namespace divnav::dataflow
