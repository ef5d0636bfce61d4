#pragma once
/// @file ground_truth_msg.hpp
/// SIMULATION ONLY: the agent's true pose and the current episode's answer. Only the evaluation
/// reads this topic; no stage of the navigation pipeline may subscribe to it.

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

struct GroundTruthTarget {
  std::string instruction;
  std::string kind;  ///< simple, attribute, proximity, non-proximity, demand, fine-grained.
  std::uint32_t instance_id = 0;
  double position_W[3] = {0, 0, 0};
};

struct GroundTruthMsg {
  MsgHeader header;
  std::uint64_t episode_id = 0;
  double agent_x_m = 0.0;
  double agent_y_m = 0.0;
  double agent_yaw_rad = 0.0;
  double path_length_m = 0.0;  ///< Distance travelled so far.
  std::vector<GroundTruthTarget> targets;
};

}  // namespace divnav::dataflow
