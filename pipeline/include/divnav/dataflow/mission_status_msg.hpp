#pragma once
/// @file mission_status_msg.hpp
/// Progress of the multi-object mission (mission -> display, evaluation, update: C resets).

#include <cstdint>
#include <string>

#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

struct MissionStatusMsg {
  MsgHeader header;
  std::uint64_t query_id = 0;
  int target_index = 0;  ///< 0-based index into the episode's targets.
  int target_count = 0;
  std::string instruction;
  std::string state;  ///< The mission state machine's state name.
  std::uint64_t step = 0;
  double distance_to_goal_m = -1.0;  ///< -1: no goal.
  int found = 0;                     ///< Targets reported FOUND so far.
  bool finished = false;             ///< Every target done (found or given up).
  /// Searches restarted in this query (no goal left: the searched map C reset, as OneMap). The
  /// request itself travels with the frames (MsgHeader::search_epoch); this is for display.
  std::uint32_t checked_resets = 0;
  /// state "terminated_not_found": why (nav::terminationReasonName: step_budget, no_candidates,
  /// approach_timeout); empty otherwise. The evaluation's TNF causes come from here.
  std::string termination;
};

}  // namespace divnav::dataflow
