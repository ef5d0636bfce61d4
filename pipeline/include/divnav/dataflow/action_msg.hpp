#pragma once
/// @file action_msg.hpp
/// A motion command for the robot or the simulated agent (mission/nav -> sim or robot driver).

#include <cstdint>

#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

enum class ActionKind : std::uint8_t {
  kStop,         ///< Do nothing this step.
  kMoveForward,  ///< Discrete: 0.25 m forward (simulation default).
  kTurnLeft,     ///< Discrete: 15 deg counter-clockwise.
  kTurnRight,    ///< Discrete: 15 deg clockwise.
  kVelocity,     ///< Continuous: linear_mps / angular_radps for duration_s.
};

struct ActionMsg {
  MsgHeader header;             ///< source_seq: the observation the decision was made on.
  std::uint64_t action_id = 0;  ///< +1 per command.
  ActionKind kind = ActionKind::kStop;
  double linear_mps = 0.0;
  double angular_radps = 0.0;
  double duration_s = 0.0;
};

}  // namespace divnav::dataflow
