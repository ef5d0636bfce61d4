#pragma once
/// @file recorder.hpp
/// Records the pipeline's DDS topics into an MCAP file as they are on the wire: each sample's
/// CDR bytes (with their encapsulation header) under a channel named by the DDS topic
/// (divnav/observation), message encoding `cdr`, schema = the topic type's scoped name
/// (divnav::msg::Observation) with idl/DivNav.idl as `omgidl` text. log_time is this process's
/// CLOCK_REALTIME at receipt, publish_time the writer's source timestamp. ROS 2 topics
/// (RecordOptions::ros2_topics) likewise, under their ROS 2 name with a `ros2msg` schema. Samples
/// are not decoded, so recording costs one copy per sample. A reader thread of its own; stop() ends
/// it.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/mcap/mcap_writer.hpp"

namespace divnav::record {

/// idl/DivNav.idl, as the build found it.
const char* divnavIdlText() noexcept;

struct RecordOptions {
  std::string out_path;
  /// The pipeline's topics, e.g. {"observation", "mission_status"}; empty: all of them, unless
  /// ROS 2 topics are given (then none).
  std::vector<std::string> topics;
  /// A ROS 2 robot's topics as "NAME=TYPE", e.g. "/odom=nav_msgs/msg/Odometry" (types of
  /// ros2_catalog.hpp): recorded under their ROS 2 name with the `ros2msg` schema, as rosbag2's
  /// MCAP storage does; a file of ROS 2 topics only has the `ros2` profile.
  std::vector<std::string> ros2_topics;
  mcap::Compression compression = mcap::Compression::kZstd;
  std::size_t chunk_size = 4 << 20;
};

struct RecordResult {
  std::map<std::string, std::uint64_t> messages;  ///< Per topic.
  std::uint64_t bytes = 0;                        ///< The file's size.
  double seconds = 0.0;
};

class Recorder {
 public:
  /// Opens the file, creates a reader per topic in `participant` and starts recording.
  /// kInvalidArgument for a topic that is not one of the pipeline's (the message lists them).
  static Expected<std::unique_ptr<Recorder>> start(const dds::Participant& participant,
                                                   const RecordOptions& options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  /// Stops, takes what is still in the readers, closes the file.
  Expected<RecordResult> stop();
  /// Messages recorded so far (any thread).
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }

 private:
  struct Channel;
  Recorder() = default;
  void run();
  Status drainAll();
  /// A reader of `dds_name` (with `qos`) recording into channel `channel_id`, on the waitset.
  Status addReader(const dds::Participant& participant, const std::string& topic,
                   std::uint16_t channel_id, const dds_topic_descriptor_t* descriptor,
                   const std::string& dds_name, const dds_qos_t* qos);

  std::vector<std::unique_ptr<Channel>> channels_;
  std::unique_ptr<mcap::Writer> writer_;
  dds_entity_t waitset_ = 0;
  dds_entity_t guard_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> count_{0};
  Status error_ = Status::ok();
  std::int64_t start_ns_ = 0;
};

}  // namespace divnav::record
