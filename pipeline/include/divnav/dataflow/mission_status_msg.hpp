#pragma once
/// @file mission_status_msg.hpp
/// Progress of the multi-object mission (mission -> display, evaluation, update: C resets).

#include <cstdint>
#include <string>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/nav/mission_state.hpp"

namespace divnav::dataflow {

struct MissionStatusMsg {
  MsgHeader header;
  std::uint64_t query_id = 0;
  int target_index = 0;  ///< 0-based index into the episode's targets.
  int target_count = 0;
  std::string instruction;
  nav::MissionState state = nav::MissionState::kIdle;
  std::uint64_t step = 0;
  double distance_to_goal_m = -1.0;  ///< -1: no goal.
  int found = 0;                     ///< Targets reported FOUND so far.
  bool finished = false;             ///< Every target done (found or given up).
  /// Searches restarted in this query (no goal left: the searched map C reset, as OneMap). The
  /// request itself travels with the frames (MsgHeader::search_epoch); this is for display.
  std::uint32_t checked_resets = 0;
  /// Validation requests sent and places rejected since the mission began (the evaluation counts
  /// a target's share from them), and approaches that timed out in this query.
  std::uint64_t validations = 0;
  std::uint64_t rejections = 0;
  std::uint32_t approach_timeouts = 0;
  /// state kTerminatedNotFound: why the search gave up (step budget, no candidates, approach
  /// timeout); kNone otherwise. The evaluation's TNF causes come from here.
  nav::TerminationReason termination = nav::TerminationReason::kNone;
  /// kConstraintNotSatisfied / kNotUnderstood: the evidence or the reason in words ("" else),
  /// at most 1024 bytes.
  std::string termination_detail;
};

}  // namespace divnav::dataflow
