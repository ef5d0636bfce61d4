#pragma once
/// @file replayer.hpp
/// Publishes an MCAP file written by the recorder (recorder.hpp) back onto the pipeline's DDS
/// topics, sample by sample as recorded (raw CDR, not decoded here: the receiving bridges
/// validate every sample as they validate live ones), at the recorded pace scaled by `rate`, or
/// as fast as possible. A channel is replayed only if its topic is one of the pipeline's and its
/// schema names the same type; other channels are skipped and reported. A sample Cyclone cannot
/// read as that type is not sent and is counted rejected. Channels of a known ROS 2 type
/// (ros2msg schema, ros2_catalog.hpp) go back on their rt/ topic.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dds/participant.hpp"

namespace divnav::record {

struct ReplayOptions {
  std::string in_path;
  double rate = 1.0;                ///< 2: twice as fast as recorded.
  bool max_speed = false;           ///< No pacing at all.
  std::vector<std::string> topics;  ///< Empty: every replayable channel.
  /// ROS 2 samples with a std_msgs/Header (and each transform of a tf2_msgs/TFMessage) get their
  /// header stamp moved as if recorded now (the first message's log time = the replay's start,
  /// on CLOCK_REALTIME, scaled by `rate`), as a robot's live stream would be: a recording's own
  /// stamps are hours or days old by the time it is replayed, and ros2_ingest refuses stale
  /// frames. The pipeline's own topics are sent as recorded.
  bool restamp = false;
  /// Before the first sample: wait this long for each writer to match a reader (0: not).
  double discovery_wait_s = 2.0;
};

struct ReplayResult {
  std::map<std::string, std::uint64_t> published;  ///< Per topic.
  std::map<std::string, std::string> skipped;      ///< Channel topic -> why.
  std::uint64_t rejected = 0;                      ///< Samples Cyclone could not read.
  double seconds = 0.0;
  double recorded_seconds = 0.0;  ///< From the first to the last replayed log_time.
};

/// Replays the file; `stop` (may be null) ends it early.
Expected<ReplayResult> replay(const dds::Participant& participant, const ReplayOptions& options,
                              const std::atomic<bool>* stop = nullptr);

}  // namespace divnav::record
