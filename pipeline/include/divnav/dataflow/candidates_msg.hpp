#pragma once
/// @file candidates_msg.hpp
/// Scored frontier and cluster candidates of one selection step (select -> mission, display).

#include <cstdint>
#include <vector>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/nav/nav_candidate.hpp"

namespace divnav::dataflow {

struct CandidatesMsg {
  MsgHeader header;
  std::uint64_t query_id = 0;
  std::vector<nav::NavCandidate> items;
  int chosen_index = -1;  ///< The goal the selector holds (index into items), -1 if none.
};

}  // namespace divnav::dataflow
