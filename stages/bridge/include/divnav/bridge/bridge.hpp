#pragma once
/// @file bridge.hpp
/// Carries a process's in-process topics (dataflow::Bus) over Cyclone DDS. After every stage of
/// the process has connect()ed, attach() looks at each topic of the bus:
///   - a local producer exists: the bridge subscribes to it like any local reader, and a send
///     thread writes each message to DDS topic "divnav/<name>". A reliable write may block (flow
///     control), so it never runs on the producing stage's thread: publishing stays a pointer
///     hand-over and a stage's tick never waits for the network. By default every written topic
///     has a send thread of its own (BridgeOptions::send_thread_per_topic), so a topic's message
///     never waits behind another topic's write; with one send thread per process it writes the
///     topics whose last message was smallest first (a pose does not wait behind a 2 MB frame);
///   - local subscribers but no local producer: a DDS reader (ignore-local) is created and the
///     bridge becomes the topic's producer; one receive thread per process (a waitset over all
///     readers) validates each sample, converts it into a pooled message and publishes it.
/// Stage code never sees DDS. QoS comes from the topic's TopicKind (qosFor()).
///
/// Why a receive thread and not the reader listener: Cyclone calls a listener for remote data on
/// its receive thread, so converting multi-MB samples there would stall every other reader of the
/// process (and its acks/heartbeats); one thread of our own is also unambiguously the single
/// producer of every bridged topic, with no locks between it and the stage threads.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/topic_kind.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/runtime/stage_health.hpp"
#include "divnav/runtime/wake_signal.hpp"

namespace divnav::bridge {

struct BridgeOptions {
  /// History depth (samples, i.e. chunks for cell_measurements) kept for late or restarted
  /// readers of durable streams.
  std::int32_t durable_depth = 256;
  /// Cells per CellMeasurements chunk (<= kMaxChunkCells).
  std::uint32_t chunk_cells = 1024;
  /// How long a reliable write may block when the readers' buffers are full (on the send
  /// thread, never on a stage's).
  std::int64_t max_blocking_ms = 1000;
  /// Stream and event topics: samples kept for a reader that matches late (discovery at
  /// start-up, a restart).
  std::int32_t stream_history = 16;
  /// Sensor topics (observation, patch embeddings, detections) promise a sample at least this
  /// often (writer) and expect one (reader): 4 periods of 625 ms. A miss is counted and logged on
  /// the receiving side (a stalled camera, encoder or detector).
  std::int64_t sensor_deadline_ms = 2500;
  /// Automatic liveliness lease on every topic: a reader notices a dead writer process this long
  /// after its last sign of life (counted and logged).
  std::int64_t liveliness_lease_ms = 3000;
  /// QoS that Cyclone 0.10.2's shared-memory (iceoryx) transport accepts, so that a process on a
  /// config with <SharedMemory><Enable>true</Enable> moves samples through /dev/shm instead of
  /// UDP (dds-notes.md sec. 5; docs/benchmarks.md "Shared memory"). What it gives up: no
  /// deadline on the sensor topics (a stalled producer is noticed by liveliness only), KEEP_LAST
  /// instead of KEEP_ALL on streams and events (a reader more than kShmDepth samples behind
  /// loses the oldest instead of holding the writer back) and at most kShmDepth samples of
  /// history for a late or restarted reader (durable streams keep durable_depth on UDP).
  /// Readers do not ignore local writers (iceoryx needs that); a bridged topic never has a local
  /// writer and a local reader in one process, so nothing is read back.
  bool shared_memory_qos = false;
  /// With shared_memory_qos: only the sensor topics (observation, patch embeddings, pose,
  /// detections: the multi-MB frames) take the iceoryx QoS; every other topic keeps its own QoS
  /// (KEEP_ALL streams, the durable depth, readers ignoring local), which iceoryx refuses, so it
  /// travels over UDP. The sensor topics still lose their deadline.
  bool shared_memory_sensors_only = false;
  /// Whether a topic of `kind` takes the iceoryx QoS under these options.
  bool sharedMemoryFor(dataflow::TopicKind kind) const noexcept {
    return shared_memory_qos &&
           (!shared_memory_sensors_only || kind == dataflow::TopicKind::kSensor);
  }
  /// One send thread per written topic (true) or one per process writing every topic in turn,
  /// smallest last message first (false). Per topic, a message waits only for the writes of its
  /// own topic's earlier messages (docs/benchmarks.md "Send threads").
  bool send_thread_per_topic = true;
  static constexpr std::int32_t kShmDepth = 16;  ///< iceoryx 2.0's publisher history bound.
  /// TEST ONLY (fault injection, `divnav faults`): delays or reorders what this process sends on
  /// one topic, at the application level, because this kernel has no netem. Off unless `topic`
  /// is set. The bridge logs a warning when it is on.
  struct SendFault {
    std::string topic;               ///< Local topic name ("cell_measurements"); empty: off.
    std::int64_t delay_ms = 0;       ///< Every message is written this long after its publish.
    std::int32_t reorder_every = 0;  ///< Every Nth message is written after the one after it.
  };
  SendFault test_send_fault;
};

/// The QoS a topic of `kind` uses (writer and reader alike; readers add ignore-local).
dds::QosBuilder qosFor(dataflow::TopicKind kind, const BridgeOptions& options);

/// Counters of one bridged topic (relaxed atomics: statistics).
struct TopicBridgeStats {
  std::atomic<std::uint64_t> written{0};          ///< Local messages sent (whole messages).
  std::atomic<std::uint64_t> write_failed{0};     ///< Not sent (over a bound, DDS error).
  std::atomic<std::uint64_t> received{0};         ///< Messages published into the local topic.
  std::atomic<std::uint64_t> rejected{0};         ///< Samples refused by validation.
  std::atomic<std::uint64_t> pool_exhausted{0};   ///< Times the receive side waited for a buffer.
  std::atomic<std::uint64_t> deadline_missed{0};  ///< Sensor input silent past its deadline.
  std::atomic<std::uint64_t> writers_lost{0};     ///< Matched writers that lost liveliness.
  std::atomic<std::int64_t> max_write_ns{0};      ///< Longest write (send thread): flow control.
};

/// Per-hop latency of a received topic: sender's local publish -> this process's local publish,
/// so encode + DDS + decode. The writer sends the wall-clock time of the local publish as the
/// samples' DDS source timestamp, so the hop is measured on CLOCK_REALTIME and means the same
/// across hosts whose clocks are synchronised (chrony/PTP; docs/conventions.md). Whole messages
/// (a chunked frame counts once, at its last chunk).
struct HopSummary {
  std::size_t count = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  double mean_bytes = 0.0;  ///< Payload bytes per message (sequence contents + fixed part).
  /// Of the hop, the receiving side's own part: dds_take of the message's samples (the copy out
  /// of Cyclone's serdata) plus the codec's decode and validation, median.
  double take_decode_p50_us = 0.0;
};

/// The sending side of a hop, per message (writer bridges): how long it waited in its send
/// thread's queue (its local publish -> the thread starting its write: the writes before it on
/// that thread, i.e. its own topic's earlier messages, or with one send thread per process every
/// topic's) and how long the write took (encode + dds_write: serialisation and the sendmsg calls
/// of every fragment, or a reliable writer blocking).
struct SendSummary {
  std::size_t count = 0;
  double queue_p50_us = 0.0;
  double write_p50_us = 0.0;
};

/// One bridged topic (a writer or a reader).
class TopicBridge {
 public:
  virtual ~TopicBridge() = default;
  const std::string& topic() const noexcept { return topic_; }
  bool isWriter() const noexcept { return writer_; }
  const TopicBridgeStats& stats() const noexcept { return stats_; }
  /// Remote endpoints matched right now (readers for a writer, writers for a reader).
  virtual std::uint32_t matched() const noexcept { return 0; }
  /// Receive side: the reader entity (for the waitset); 0 for writers.
  virtual dds_entity_t readerHandle() const noexcept { return 0; }
  /// Receive thread: takes everything in the reader's cache. Returns true if it stopped because
  /// the local topic had no free message buffer (every slot still held by a subscriber): the
  /// samples stay in the DDS reader cache and are taken once the subscriber lets go (backpressure
  /// instead of loss).
  virtual bool drain() { return false; }
  /// Receive thread (every 200 ms): counts and logs missed deadlines and lost writers.
  virtual void checkPeers() {}
  /// Writer side: waits until matched readers acknowledged everything (shutdown).
  virtual Status flush(std::int64_t /*timeout_ms*/) { return Status::ok(); }
  /// Send thread (writer side): writes every message queued since the last call. Returns the
  /// number written.
  virtual std::size_t sendQueued() { return 0; }
  /// Send thread: when the next message held by the test fault shim is due (INT64_MAX: none).
  virtual std::int64_t nextDueNs() const noexcept { return INT64_MAX; }
  /// Send thread, at stop: writes every message the test fault shim still holds.
  virtual void releaseHeld() {}
  /// Receive side, after BridgeSet::stop(): hop latencies recorded so far (up to 100000).
  HopSummary hopSummary() const;
  /// Writer side, after BridgeSet::stop(): send queue and write times so far (up to 100000).
  SendSummary sendSummary() const;
  /// Writer side: payload bytes of the last message written (a send thread serving several
  /// topics orders its writes by it: small messages first, so a pose does not wait behind a 2 MB
  /// frame).
  std::uint64_t lastSentBytes() const noexcept { return last_sent_bytes_; }

 protected:
  TopicBridge(std::string topic, bool writer) : topic_(std::move(topic)), writer_(writer) {}
  std::string topic_;
  bool writer_;
  TopicBridgeStats stats_;
  std::vector<std::int64_t> hop_ns_;    ///< Receive thread only (read after stop).
  std::vector<std::uint64_t> bytes_;    ///< Same.
  std::vector<std::int64_t> local_ns_;  ///< Same: take + decode of each message.
  std::uint64_t pending_bytes_ = 0;     ///< Bytes of the chunks of the message being assembled.
  std::int64_t pending_local_ns_ = 0;   ///< Take + decode time of those chunks.
  std::vector<std::int64_t> queue_ns_;  ///< Writer: its send thread only (read after stop).
  std::vector<std::int64_t> write_ns_;  ///< Same.
  std::uint64_t last_sent_bytes_ = 0;   ///< Same (read by the send thread itself).
};

/// The bridges of one process.
class BridgeSet {
 public:
  /// Attaches bridges to every topic of `bus` (before bus.freeze()). `health` (may be null) gets
  /// the rejected / lost counts of all bridges, so they show on the StageHealth topic. Topics the
  /// registry has no codec for, or whose type differs from the registered one, are an error.
  static Expected<std::unique_ptr<BridgeSet>> attach(dataflow::Bus& bus,
                                                     const dds::Participant& participant,
                                                     const BridgeOptions& options,
                                                     runtime::StageHealth* health);
  ~BridgeSet();
  BridgeSet(const BridgeSet&) = delete;
  BridgeSet& operator=(const BridgeSet&) = delete;

  /// Starts the receive thread (if any topic is read) and the send threads (if any is written).
  /// After bus.freeze().
  Status start();
  /// Stops the receive thread; the send threads write what is still queued and stop; then wait
  /// up to timeout_ms for the writers' last samples to be acknowledged.
  void stop(std::int64_t flush_timeout_ms = 500);

  const std::vector<std::unique_ptr<TopicBridge>>& bridges() const noexcept { return bridges_; }
  /// Send threads running (one per written topic, or one for all; 0 before start()).
  std::size_t sendThreads() const noexcept;
  std::uint64_t totalRejected() const noexcept;
  /// One log line per received topic with its hop latency (call after stop()).
  void logHopSummaries(const std::string& process) const;
  /// The bridge of `topic` (nullptr if the topic is not bridged in this process).
  const TopicBridge* find(const std::string& topic) const noexcept;

 private:
  /// A send thread and the writers it serves (one, or every writer of the process).
  struct SendLane {
    /// Notified by every local publish of the lane's topics; the lane's thread sleeps on it.
    runtime::WakeSignal wake;
    std::thread thread;
    std::vector<TopicBridge*> writers;  ///< The lane's write order (runSend).
  };

  BridgeSet() = default;
  void run();
  void runSend(SendLane& lane);

  const dds::Participant* participant_ = nullptr;
  std::vector<std::unique_ptr<TopicBridge>> bridges_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::vector<std::unique_ptr<SendLane>> lanes_;  ///< Stable addresses: the mailboxes hold &wake.
  std::atomic<bool> send_stop_{false};
  dds_entity_t waitset_ = 0;
  dds_entity_t guard_ = 0;
};

/// Topic names the registry can bridge (every dataflow message type; "divnav/" + name on DDS).
std::vector<std::string> bridgeableTopics();

/// A bridged topic as it is on the wire, for tools that move raw samples without decoding them
/// (divnav record / replay).
struct WireTopic {
  std::string topic;      ///< observation
  std::string dds_name;   ///< divnav/observation
  std::string type_name;  ///< divnav::msg::Observation (the IDL's scoped name)
  const dds_topic_descriptor_t* descriptor = nullptr;
  dataflow::TopicKind kind = dataflow::TopicKind::kStream;
};
std::vector<WireTopic> wireTopics();

}  // namespace divnav::bridge
