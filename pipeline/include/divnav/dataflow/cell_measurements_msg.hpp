#pragma once
/// @file cell_measurements_msg.hpp
/// One frame's sparse cell measurements (integrate -> update). Over DDS it travels in chunks of at
/// most 1024 cells; the bridge reassembles them, so stages always see a whole frame.

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/map/cell_measurements.hpp"

namespace divnav::dataflow {

struct CellMeasurementsMsg {
  MsgHeader header;
  int grid_size_x = 0;  ///< The grid the cell indices refer to (checked by the update stage).
  int grid_size_y = 0;
  double cell_size_m = 0.0;
  CellMeasurements cells;
};

}  // namespace divnav::dataflow
