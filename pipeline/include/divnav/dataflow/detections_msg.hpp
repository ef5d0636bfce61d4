#pragma once
/// @file detections_msg.hpp
/// Open-vocabulary detections of the primary target in one observation (detect -> mission).

#include <cstdint>
#include <vector>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/perception/detector.hpp"

namespace divnav::dataflow {

struct DetectionItem {
  Detection detection;  ///< label, score, box, instance_id (simulation ground truth, else 0).
  bool has_position = false;
  double position_W[3] = {0, 0, 0};  ///< Object centre in the world frame (from depth in the box).
};

struct DetectionsMsg {
  MsgHeader header;            ///< source_seq: the observation.
  std::uint64_t query_id = 0;  ///< The query whose primary target was searched for.
  std::vector<DetectionItem> items;
};

}  // namespace divnav::dataflow
