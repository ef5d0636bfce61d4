#pragma once
/// @file validation_msgs.hpp
/// Validation of a candidate object against the original instruction (mission <-> validate).

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/language/decomposition.hpp"
#include "divnav/perception/detector.hpp"

namespace divnav::dataflow {

struct ValidationRequestMsg {
  MsgHeader header;
  std::uint64_t request_id = 0;
  std::uint64_t query_id = 0;
  std::string instruction;
  Decomposition decomposition;
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;      ///< The camera frame at the candidate, RGB.
  std::vector<std::uint32_t> labels;  ///< Simulation only (the offline validator reads them).
  PixelBox box;
  double candidate_W[3] = {0, 0, 0};
};

struct ValidationResultMsg {
  MsgHeader header;
  std::uint64_t request_id = 0;
  std::uint64_t query_id = 0;
  bool ok = false;  ///< False: the validator failed (timeout, unreachable); see reason.
  bool primary_present = false;
  bool constraint_holds = false;
  std::string reason;
  std::int64_t latency_ns = 0;  ///< Request received -> result published.
  bool confirmed() const noexcept { return ok && primary_present && constraint_holds; }
};

}  // namespace divnav::dataflow
