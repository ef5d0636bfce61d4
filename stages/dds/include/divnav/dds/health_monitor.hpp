#pragma once
/// @file health_monitor.hpp
/// Reads the StageHealth topic (topic_names::kStageHealth, one keyed sample per stage) and keeps
/// the newest sample of every stage on the domain: the launcher's and the demo's health table.

#include <map>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/topic.hpp"
#include "divnav/runtime/health_table.hpp"

namespace divnav::dds {

/// NOT thread safe (one thread polls it).
class HealthMonitor {
 public:
  static Expected<HealthMonitor> create(const Participant& participant);

  /// Takes every sample that arrived since the last call.
  void poll();
  /// The newest sample of `stage` (zeroed if none arrived).
  divnav_msg_StageHealth latest(const std::string& stage) const;
  /// One row per stage seen, in process then stage order. The process's bridge entries
  /// ("<process>.bridge") are included.
  std::vector<runtime::HealthRow> rows() const;
  /// The newest sample of every stage seen (process, host, version, config digest included).
  std::vector<divnav_msg_StageHealth> samples() const;

 private:
  HealthMonitor() = default;
  Topic<divnav_msg_StageHealth> topic_;
  Reader<divnav_msg_StageHealth> reader_;
  Sample<divnav_msg_StageHealth> sample_;
  std::map<std::string, divnav_msg_StageHealth> latest_;
};

/// The runtime counters of a StageHealth sample (the inverse of toHealthMessage).
runtime::StageHealthSnapshot fromHealthMessage(const divnav_msg_StageHealth& m) noexcept;

}  // namespace divnav::dds
