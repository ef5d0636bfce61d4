#pragma once
/// @file health_table.hpp
/// The health of a running graph as a person reads it: one row per stage (ticks, overruns,
/// skipped ticks, dropped / lost / rejected / stale inputs, deadline misses, tick duration and
/// input age p50 / p99), and a warning for every stage that overran its period on more than 5 %
/// of its ticks. `divnav launch` prints it on exit, `divnav demo` at the end of a run.

#include <string>
#include <vector>

#include "divnav/runtime/stage_health.hpp"

namespace divnav::runtime {

struct HealthRow {
  std::string process;  ///< Empty in-process.
  std::string stage;
  StageHealthSnapshot health;
};

/// Overruns above this share of the ticks get a warning line.
inline constexpr double kOverrunWarnShare = 0.05;

/// A fixed-width text table, one line per row (in the given order), with a header line.
std::string formatHealthTable(const std::vector<HealthRow>& rows);
/// "warning: stage 'x' (process p) overran its 625 ms period on 12 of 200 ticks (6.0 %)" for each
/// row above kOverrunWarnShare.
std::vector<std::string> healthWarnings(const std::vector<HealthRow>& rows);

}  // namespace divnav::runtime
