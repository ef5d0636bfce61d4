#pragma once
/// @file path_msg.hpp
/// The path the mission stage follows (mission -> display, evaluation pictures): the planned
/// waypoints from the robot to the current goal, and what the goal is.

#include <cstdint>
#include <vector>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/nav/plan_error.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::dataflow {

struct PathMsg {
  MsgHeader header;  ///< source_seq: the observation the plan was made from.
  std::uint64_t query_id = 0;
  bool has_goal = false;
  bool goal_is_object = false;  ///< Approaching a detected object (else a frontier / cluster).
  nav::Waypoint goal;
  std::vector<nav::Waypoint> waypoints;  ///< Start first; empty when planning failed.
  double cost = 0.0;
  double length_m = 0.0;
  nav::PlanError plan_error = nav::PlanError::kNone;  ///< kNone when a path was found.
};

}  // namespace divnav::dataflow
