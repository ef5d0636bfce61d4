#pragma once
/// @file layers_msg.hpp
/// The binary layers O, E, C, N (+ occupied before dilation) over the whole grid (update ->
/// select, mission), and the robot position of the frame they include.

#include <cstdint>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/map/exploration_layers.hpp"

namespace divnav::dataflow {

struct LayersMsg {
  MsgHeader header;
  double cell_size_m = 0.0;
  std::uint64_t map_epoch = 0;
  std::uint64_t query_id = 0;  ///< The query whose searched layer C this is.
  ExplorationLayers layers;
};

}  // namespace divnav::dataflow
