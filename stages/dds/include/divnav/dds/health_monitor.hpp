#pragma once
/// @file health_monitor.hpp
/// Reads the StageHealth topic (topic_names::kStageHealth, one keyed sample per stage) and keeps
/// the newest sample of every stage on the domain: the launcher's and the demo's health table.

#include <cstdint>
#include <map>
#include <optional>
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
  /// This host's CLOCK_REALTIME minus the clock of `process` on `host`, estimated from its
  /// samples' wall stamps: the smallest (receipt - stamp) over the last complete window of
  /// kClockWindow samples, so a sample that waited for a poll (or a stored one delivered late)
  /// only makes it larger. Positive: the peer's clock is behind. nullopt until a window is full.
  /// The transit time (sub-millisecond on a LAN) is included.
  std::optional<std::int64_t> clockLagNs(const std::string& process, const std::string& host) const;
  static constexpr int kClockWindow = 8;

 private:
  HealthMonitor() = default;
  Topic<divnav_msg_StageHealth> topic_;
  Reader<divnav_msg_StageHealth> reader_;
  Sample<divnav_msg_StageHealth> sample_;
  std::map<std::string, divnav_msg_StageHealth> latest_;
  struct PeerClock {
    std::int64_t window_min = INT64_MAX;
    int in_window = 0;
    std::optional<std::int64_t> estimate;
  };
  std::map<std::string, PeerClock> clocks_;  ///< By "process@host".
};

/// The runtime counters of a StageHealth sample (the inverse of toHealthMessage).
runtime::StageHealthSnapshot fromHealthMessage(const divnav_msg_StageHealth& m) noexcept;

}  // namespace divnav::dds
