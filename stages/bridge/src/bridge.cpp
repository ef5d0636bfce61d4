#include "divnav/bridge/bridge.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <typeindex>

#include "divnav/bridge/codecs.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/topic.hpp"
#include "divnav/dds/waitset.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::bridge {

using dataflow::TopicKind;

dds::QosBuilder qosFor(TopicKind kind, const BridgeOptions& o) {
  dds::QosBuilder q;
  q.livelinessAutomatic(o.liveliness_lease_ms);
  if (o.sharedMemoryFor(kind)) {
    // Cyclone 0.10.2 takes the iceoryx path only for KEEP_LAST, no deadline, and volatile or
    // transient-local within iceoryx's history (BridgeOptions::shared_memory_qos). The reader's
    // depth is also its iceoryx queue: a burst of tiles (keyed state) needs more than one.
    const std::int32_t depth = kind == TopicKind::kSensor ? 1 : BridgeOptions::kShmDepth;
    q.reliable(o.max_blocking_ms).keepLast(depth).transientLocal(depth);
    if (kind != TopicKind::kSensor && kind != TopicKind::kStream && kind != TopicKind::kEvent) {
      q.autodispose(false);
    }
    return q;
  }
  switch (kind) {
    case TopicKind::kSensor:
      q.reliable(o.max_blocking_ms).keepLast(1).transientLocal(1).deadline(o.sensor_deadline_ms);
      break;
    case TopicKind::kStream:
    case TopicKind::kEvent:
      q.reliable(o.max_blocking_ms).keepAll().transientLocal(o.stream_history);
      break;
    case TopicKind::kDurableStream:
      q.reliable(o.max_blocking_ms)
          .keepLast(o.durable_depth)
          .transientLocal(o.durable_depth)
          .autodispose(false);
      break;
    case TopicKind::kKeyedState:
    case TopicKind::kState:
      q.reliable(o.max_blocking_ms).keepLast(1).transientLocal(1).autodispose(false);
      break;
  }
  return q;
}

namespace {

std::string ddsName(const std::string& topic) { return "divnav/" + topic; }

/// First 5, then every 100th.
bool shouldLog(std::uint64_t n) { return n <= 5 || n % 100 == 0; }

template <typename Codec>
Codec makeCodec(const BridgeOptions&) {
  return Codec();
}
template <>
CellMeasurementsCodec makeCodec<CellMeasurementsCodec>(const BridgeOptions& o) {
  return CellMeasurementsCodec(o.chunk_cells);
}

template <typename Seq>
std::uint64_t seqBytes(const Seq& q) {
  return static_cast<std::uint64_t>(q._length) * sizeof(*q._buffer);
}
/// Payload bytes of a sample: the fixed part plus the big sequences (what crosses the wire).
template <typename Idl>
std::uint64_t payloadBytes(const Idl&) {
  return sizeof(Idl);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_Observation& s) {
  return sizeof(s) + seqBytes(s.rgb) + seqBytes(s.depth_m) + seqBytes(s.labels);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_PatchEmbeddings& s) {
  return sizeof(s) + seqBytes(s.data);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_CellMeasurements& s) {
  return sizeof(s) + seqBytes(s.cell_index) + seqBytes(s.c_new) + seqBytes(s.o_new) +
         seqBytes(s.obstacle_weight) + seqBytes(s.features);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_MapTile& s) {
  return sizeof(s) + seqBytes(s.precision) + seqBytes(s.checked_precision) + seqBytes(s.obstacle) +
         seqBytes(s.features_f32) + seqBytes(s.features_f16);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_ExplorationLayers& s) {
  return sizeof(s) + seqBytes(s.observed) + seqBytes(s.explored) + seqBytes(s.searched) +
         seqBytes(s.navigable) + seqBytes(s.occupied);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_QuerySet& s) {
  return sizeof(s) + seqBytes(s.embeddings) + seqBytes(s.texts) + seqBytes(s.relation_embeddings) +
         seqBytes(s.relation_texts) + seqBytes(s.decomposition.relations);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_SimilarityMaps& s) {
  return sizeof(s) + seqBytes(s.values);
}
template <>
std::uint64_t payloadBytes(const divnav_msg_CombinedMap& s) {
  return sizeof(s) + seqBytes(s.values) + seqBytes(s.evidence_texts);
}

template <typename Codec>
class WriterBridge final : public TopicBridge {
 public:
  using Msg = typename Codec::Msg;
  using Idl = typename Codec::Idl;

  WriterBridge(std::string topic, Codec codec, runtime::StageHealth* health)
      : TopicBridge(std::move(topic), true), codec_(std::move(codec)), health_(health) {
    // Every sample of a message carries the wall-clock time of its local publish as its DDS
    // source timestamp, so a reader on any host takes the hop from the shared clock.
    write_ = [this](const Idl& s) {
      sent_bytes_ += payloadBytes(s);
      return writer_.writeTimestamped(s, source_wall_ns_);
    };
  }

  Status init(dataflow::LocalTopic<Msg>& local, const dds::Participant& p,
              const BridgeOptions& options, runtime::WakeSignal* send_wake) {
    auto t = dds::Topic<Idl>::create(p, ddsName(topic_));
    if (!t) return t.status();
    dds_topic_ = std::move(*t);
    const dds::QosBuilder qos = qosFor(local.kind(), options);
    auto w = dds::Writer<Idl>::create(p, dds_topic_, qos.get());
    if (!w) return w.status();
    writer_ = std::move(*w);
    // Sensor frames: only the newest matters (a frame the send thread had no time for is
    // replaced, and counted); every other kind is sent in order, message by message.
    const dataflow::Delivery delivery = local.kind() == dataflow::TopicKind::kSensor
                                            ? dataflow::Delivery::kLatest
                                            : dataflow::Delivery::kQueue;
    queued_ = dataflow::Subscription<Msg>(local.addMailbox(delivery, send_wake, nullptr));
    if (options.test_send_fault.topic == topic_) {
      fault_ = options.test_send_fault;
      held_.reserve(kMaxHeld);
      spdlog::warn(
          "[bridge {}] TEST FAULT SHIM on: every message {} ms late, every {}th one "
          "reordered (test use only)",
          topic_, fault_.delay_ms, fault_.reorder_every);
    }
    return Status::ok();
  }

  std::size_t sendQueued() override {
    std::size_t n = 0;
    if (fault_.topic.empty()) {
      while (auto m = queued_.take()) {
        send(*m);
        ++n;
      }
    } else {
      // One at a time, so that a held-back message goes behind the very next one.
      while (auto m = queued_.take()) {
        hold(std::move(m), dataflow::monotonicNowNs());
        n += releaseDue(dataflow::monotonicNowNs(), false);
      }
      n += releaseDue(dataflow::monotonicNowNs(), false);
    }
    const std::uint64_t dropped = queued_.dropped();
    if (dropped > dropped_seen_) {
      const std::uint64_t d = dropped - dropped_seen_;
      dropped_seen_ = dropped;
      stats_.write_failed.fetch_add(d, std::memory_order_relaxed);
      if (health_ != nullptr) health_->addDropped(d);
    }
    return n;
  }

  std::int64_t nextDueNs() const noexcept override {
    std::int64_t due = held_.empty() ? INT64_MAX : held_.front().due_ns;
    if (back_.msg) due = std::min(due, back_.due_ns);
    return due;
  }
  void releaseHeld() override { (void)releaseDue(INT64_MAX, true); }

  Status flush(std::int64_t timeout_ms) override { return writer_.waitForAcks(timeout_ms); }
  std::uint32_t matched() const noexcept override {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_.handle(), &st) < 0) return 0;
    return st.current_count;
  }

 private:
  void send(const Msg& m) {
    const std::int64_t t0 = dataflow::monotonicNowNs();
    source_wall_ns_ = runtime::wallNowNs() - (t0 - m.header.publish_ns);
    sent_bytes_ = 0;
    const Status s = codec_.encode(m, write_);
    const std::int64_t took = dataflow::monotonicNowNs() - t0;
    last_sent_bytes_ = sent_bytes_;
    if (write_ns_.size() < kMaxSendTimes) {
      queue_ns_.push_back(t0 - m.header.publish_ns);
      write_ns_.push_back(took);
    }
    // relaxed: a statistic; only the send thread writes it.
    if (took > stats_.max_write_ns.load(std::memory_order_relaxed)) {
      stats_.max_write_ns.store(took, std::memory_order_relaxed);
    }
    if (!s) {
      const auto n = stats_.write_failed.fetch_add(1, std::memory_order_relaxed) + 1;
      if (health_ != nullptr) health_->addDropped(1);
      if (shouldLog(n)) {
        spdlog::warn("[bridge {}] not sent ({} so far): {}", topic_, n, s.toString());
      }
      return;
    }
    stats_.written.fetch_add(1, std::memory_order_relaxed);
  }

  // ---- the test fault shim (BridgeOptions::test_send_fault); send thread only ----
  struct Held {
    dataflow::MessageRef<Msg> msg;
    std::int64_t due_ns = 0;
    std::uint64_t index = 0;  ///< Publish order (1, 2, ...).
  };
  static constexpr std::size_t kMaxHeld = 64;  ///< More held at once are written at once.
  /// A reordered message waits at most this long for the one it goes behind.
  static constexpr std::int64_t kMaxBackNs = 1'000'000'000;

  void hold(dataflow::MessageRef<Msg> m, std::int64_t now) {
    ++shim_count_;
    if (fault_.reorder_every > 0 && shim_count_ % fault_.reorder_every == 0 && !back_.msg) {
      back_ = {std::move(m), now + std::max<std::int64_t>(fault_.delay_ms * 1'000'000, kMaxBackNs),
               shim_count_};
      return;
    }
    if (held_.size() >= kMaxHeld) {  // bounded: the shim never holds the pool's every buffer
      send(*m);
      return;
    }
    held_.push_back({std::move(m), now + fault_.delay_ms * 1'000'000, shim_count_});
  }

  /// Writes the held messages due by `now` (all of them if `all`); a held-back one goes right
  /// after the first message published after it, or alone once it waited kMaxBackNs.
  std::size_t releaseDue(std::int64_t now, bool all) {
    std::size_t n = 0, due = 0;
    while (due < held_.size() && (all || held_[due].due_ns <= now)) {
      send(*held_[due].msg);
      held_[due].msg.reset();
      ++due;
      ++n;
      if (back_.msg && held_[due - 1].index > back_.index) {
        send(*back_.msg);
        back_.msg.reset();
        ++n;
      }
    }
    held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(due));
    if (back_.msg && (all || back_.due_ns <= now)) {
      send(*back_.msg);
      back_.msg.reset();
      ++n;
    }
    return n;
  }

  BridgeOptions::SendFault fault_;
  std::vector<Held> held_;
  Held back_;
  std::uint64_t shim_count_ = 0;

  static constexpr std::size_t kMaxSendTimes = 100000;
  Codec codec_;
  runtime::StageHealth* health_;
  SampleWriter<Idl> write_;
  std::uint64_t sent_bytes_ = 0;        ///< Payload bytes of the message being written.
  std::int64_t source_wall_ns_ = 0;     ///< The message being sent: its publish, CLOCK_REALTIME.
  dataflow::Subscription<Msg> queued_;  ///< Send thread only.
  std::uint64_t dropped_seen_ = 0;
  dds::Topic<Idl> dds_topic_;
  dds::Writer<Idl> writer_;
};

template <typename Codec>
class ReaderBridge final : public TopicBridge {
 public:
  using Msg = typename Codec::Msg;
  using Idl = typename Codec::Idl;

  ReaderBridge(std::string topic, Codec codec, runtime::StageHealth* health)
      : TopicBridge(std::move(topic), false), codec_(std::move(codec)), health_(health) {}

  Status init(dataflow::LocalTopic<Msg>& local, const dds::Participant& p,
              const BridgeOptions& options, runtime::WakeSignal*) {
    local_ = &local;
    // Tiles come as one sample per tile, a whole map at once after a reload or a new query:
    // room for all of them, so a batch is never cut into pieces by a full pool (the slots are
    // only made when used).
    if (local.kind() == dataflow::TopicKind::kKeyedState) local.raiseMaxSlots(4096);
    auto t = dds::Topic<Idl>::create(p, ddsName(topic_));
    if (!t) return t.status();
    dds_topic_ = std::move(*t);
    dds::QosBuilder qos = qosFor(local.kind(), options);
    if (!options.sharedMemoryFor(local.kind())) {
      dds_qset_ignorelocal(const_cast<dds_qos_t*>(qos.get()), DDS_IGNORELOCAL_PROCESS);
    }
    auto r = dds::Reader<Idl>::create(p, dds_topic_, qos.get());
    if (!r) return r.status();
    reader_ = std::move(*r);
    local.setProducer("dds");
    return Status::ok();
  }

  static constexpr std::size_t kMaxHops = 100000;
  dds_entity_t readerHandle() const noexcept override { return reader_.handle(); }

  void checkPeers() override {
    dds_requested_deadline_missed_status_t d{};
    if (dds_get_requested_deadline_missed_status(reader_.handle(), &d) >= 0 &&
        d.total_count_change > 0) {
      const auto n = stats_.deadline_missed.fetch_add(d.total_count_change) + d.total_count_change;
      if (health_ != nullptr) health_->addDeadlineMissed(d.total_count_change);
      if (shouldLog(n)) {
        spdlog::warn(
            "[bridge {}] no sample within the deadline ({} misses so far): is the "
            "producer stalled?",
            topic_, n);
      }
    }
    dds_liveliness_changed_status_t l{};
    if (dds_get_liveliness_changed_status(reader_.handle(), &l) >= 0 &&
        l.not_alive_count_change > 0) {
      const auto n =
          stats_.writers_lost.fetch_add(l.not_alive_count_change) + l.not_alive_count_change;
      spdlog::warn("[bridge {}] a writer lost liveliness ({} so far): producer process dead?",
                   topic_, n);
    }
  }
  std::uint32_t matched() const noexcept override {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_.handle(), &st) < 0) return 0;
    return st.current_count;
  }

  bool drain() override {
    dds_sample_info_t info{};
    for (;;) {
      // A buffer first, then the sample: without a free buffer the sample stays in DDS.
      if (!pending_) {
        pending_ = local_->loan();
        if (!pending_) {
          if (!blocked_) stats_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
          blocked_ = true;
          return true;
        }
      }
      blocked_ = false;
      const std::int64_t t_take = dataflow::monotonicNowNs();
      Expected<bool> got = reader_.takeNext(in_, info);
      if (!got) {
        spdlog::error("[bridge {}] take failed: {}", topic_, got.status().toString());
        return false;
      }
      if (!*got) return false;
      pending_bytes_ += payloadBytes(in_.get());
      Expected<bool> done = codec_.decode(in_.get(), *pending_);
      pending_local_ns_ += dataflow::monotonicNowNs() - t_take;
      if (!done) {
        const auto n = stats_.rejected.fetch_add(1, std::memory_order_relaxed) + 1;
        if (health_ != nullptr) health_->addRejected(1);
        if (shouldLog(n)) {
          spdlog::warn("[bridge {}] rejected sample ({} so far): {}", topic_, n,
                       done.status().toString());
        }
        pending_ = dataflow::Loan<Msg>();
        pending_bytes_ = 0;
        pending_local_ns_ = 0;
        continue;
      }
      if (*done) {
        if (hop_ns_.size() < kMaxHops) {
          // From the writer's local publish (its DDS source timestamp, CLOCK_REALTIME) to this
          // local publish: comparable across hosts whose clocks are synchronised.
          hop_ns_.push_back(runtime::wallNowNs() - info.source_timestamp);
          bytes_.push_back(pending_bytes_);
          local_ns_.push_back(pending_local_ns_);
        }
        pending_bytes_ = 0;
        pending_local_ns_ = 0;
        local_->publish(std::move(pending_));
        stats_.received.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }

 private:
  Codec codec_;
  runtime::StageHealth* health_;
  dataflow::LocalTopic<Msg>* local_ = nullptr;
  dataflow::Loan<Msg> pending_;
  bool blocked_ = false;
  dds::Sample<Idl> in_;
  dds::Topic<Idl> dds_topic_;
  dds::Reader<Idl> reader_;  // last: deleted first
};

using Factory = std::function<Expected<std::unique_ptr<TopicBridge>>(
    dataflow::TopicBase&, const dds::Participant&, const BridgeOptions&, runtime::StageHealth*,
    runtime::WakeSignal*)>;

struct Entry {
  std::type_index type;
  Factory make;
  const dds_topic_descriptor_t* descriptor = nullptr;
  dataflow::TopicKind kind = dataflow::TopicKind::kStream;
};

template <typename Codec>
Entry entry() {
  using Msg = typename Codec::Msg;
  Factory f = [](dataflow::TopicBase& base, const dds::Participant& p, const BridgeOptions& o,
                 runtime::StageHealth* h,
                 runtime::WakeSignal* send_wake) -> Expected<std::unique_ptr<TopicBridge>> {
    auto& local = static_cast<dataflow::LocalTopic<Msg>&>(base);
    if (base.hasProducer()) {
      auto b = std::make_unique<WriterBridge<Codec>>(base.name(), makeCodec<Codec>(o), h);
      if (Status s = b->init(local, p, o, send_wake); !s) return s;
      return std::unique_ptr<TopicBridge>(std::move(b));
    }
    auto b = std::make_unique<ReaderBridge<Codec>>(base.name(), makeCodec<Codec>(o), h);
    if (Status s = b->init(local, p, o, send_wake); !s) return s;
    return std::unique_ptr<TopicBridge>(std::move(b));
  };
  return Entry{std::type_index(typeid(Msg)), std::move(f),
               dds::TopicTraits<typename Codec::Idl>::descriptor()};
}

/// The bridge registry: topic name -> message type + codec.
const std::map<std::string, Entry>& registry() {
  namespace t = dataflow::topics;
  static const std::map<std::string, Entry> r = [] {
    std::map<std::string, Entry> m;
    auto add = [&m](const t::TopicName& n, Entry e) {
      e.kind = n.kind;
      m.emplace(n.name, std::move(e));
    };
    add(t::kObservation, entry<ObservationCodec>());
    add(t::kPose, entry<PoseCodec>());
    add(t::kPatchEmbeddings, entry<PatchEmbeddingsCodec>());
    add(t::kCellMeasurements, entry<CellMeasurementsCodec>());
    add(t::kMapTiles, entry<MapTileCodec>());
    add(t::kLayers, entry<LayersCodec>());
    add(t::kQuerySet, entry<QuerySetCodec>());
    add(t::kSimilarity, entry<SimilarityCodec>());
    add(t::kCombined, entry<CombinedCodec>());
    add(t::kCandidates, entry<CandidatesCodec>());
    add(t::kPath, entry<PathCodec>());
    add(t::kAction, entry<ActionCodec>());
    add(t::kDetections, entry<DetectionsCodec>());
    add(t::kInstruction, entry<InstructionCodec>());
    add(t::kValidationRequest, entry<ValidationRequestCodec>());
    add(t::kValidationResult, entry<ValidationResultCodec>());
    add(t::kMissionStatus, entry<MissionStatusCodec>());
    add(t::kGroundTruth, entry<GroundTruthCodec>());
    return m;
  }();
  return r;
}

}  // namespace

namespace {

/// The median of non-empty `ns` (nanoseconds), in microseconds.
double medianUs(std::vector<std::int64_t> ns) {
  const auto mid = ns.begin() + static_cast<std::ptrdiff_t>(ns.size() / 2);
  std::nth_element(ns.begin(), mid, ns.end());
  return static_cast<double>(*mid) / 1e3;
}

}  // namespace

HopSummary TopicBridge::hopSummary() const {
  HopSummary out;
  out.count = hop_ns_.size();
  if (hop_ns_.empty()) return out;
  std::vector<std::int64_t> v = hop_ns_;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))] /
           1e3;
  };
  out.p50_us = at(0.5);
  out.p99_us = at(0.99);
  out.max_us = static_cast<double>(v.back()) / 1e3;
  double sum = 0.0;
  for (std::uint64_t b : bytes_) sum += static_cast<double>(b);
  out.mean_bytes = sum / static_cast<double>(bytes_.size());
  out.take_decode_p50_us = medianUs(local_ns_);
  return out;
}

SendSummary TopicBridge::sendSummary() const {
  SendSummary out;
  out.count = write_ns_.size();
  if (write_ns_.empty()) return out;
  out.queue_p50_us = medianUs(queue_ns_);
  out.write_p50_us = medianUs(write_ns_);
  return out;
}

void BridgeSet::logHopSummaries(const std::string& process) const {
  for (const auto& b : bridges_) {
    if (b->isWriter()) {
      const auto& st = b->stats();
      const SendSummary ss = b->sendSummary();
      spdlog::info(
          "[{}] sent divnav/{}: n={} failed={} max_write_ms={:.1f} queue_p50_us={:.1f} "
          "write_p50_us={:.1f}",
          process, b->topic(), st.written.load(), st.write_failed.load(),
          st.max_write_ns.load() * 1e-6, ss.queue_p50_us, ss.write_p50_us);
      continue;
    }
    const HopSummary h = b->hopSummary();
    const auto& st = b->stats();
    spdlog::info(
        "[{}] hop divnav/{}: n={} p50_us={:.1f} p99_us={:.1f} max_us={:.1f} mean_bytes={:.0f} "
        "take_decode_p50_us={:.1f} rejected={} pool_exhausted={} deadline_missed={} "
        "writers_lost={}",
        process, b->topic(), h.count, h.p50_us, h.p99_us, h.max_us, h.mean_bytes,
        h.take_decode_p50_us, st.rejected.load(), st.pool_exhausted.load(),
        st.deadline_missed.load(), st.writers_lost.load());
  }
}

std::vector<WireTopic> wireTopics() {
  std::vector<WireTopic> out;
  for (const auto& [name, e] : registry()) {
    out.push_back({name, ddsName(name), e.descriptor->m_typename, e.descriptor, e.kind});
  }
  return out;
}

std::vector<std::string> bridgeableTopics() {
  std::vector<std::string> out;
  for (const auto& kv : registry()) out.push_back(kv.first);
  return out;
}

Expected<std::unique_ptr<BridgeSet>> BridgeSet::attach(dataflow::Bus& bus,
                                                       const dds::Participant& participant,
                                                       const BridgeOptions& options,
                                                       runtime::StageHealth* health) {
  if (bus.frozen()) {
    return Status(ErrorCode::kInvalidArgument, "bridges must be attached before bus.freeze()");
  }
  if (options.chunk_cells == 0 || options.chunk_cells > divnav_msg_kMaxChunkCells ||
      options.durable_depth <= 0) {
    return Status(ErrorCode::kInvalidArgument,
                  "bridge options: chunk_cells must be 1..1024 and durable_depth > 0");
  }
  std::unique_ptr<BridgeSet> set(new BridgeSet());
  set->participant_ = &participant;
  for (const auto& [name, topic] : bus.topics()) {
    const bool produced = topic->hasProducer();
    if (!produced && topic->subscriberCount() == 0) continue;
    auto it = registry().find(name);
    if (it == registry().end()) {
      return Status(ErrorCode::kInvalidArgument,
                    "topic '" + name + "' has no DDS bridge (no codec registered)");
    }
    if (it->second.type != topic->type()) {
      return Status(ErrorCode::kInvalidArgument,
                    "topic '" + name + "' has a message type the bridge does not know");
    }
    // A topic's send lane: its own, or the process's one.
    if (set->lanes_.empty() ||
        (options.send_thread_per_topic && !set->lanes_.back()->writers.empty())) {
      set->lanes_.push_back(std::make_unique<SendLane>());
    }
    SendLane& lane = *set->lanes_.back();
    auto b = it->second.make(*topic, participant, options, health, &lane.wake);
    if (!b) return b.status();
    if ((*b)->isWriter()) lane.writers.push_back(b->get());
    spdlog::info("[bridge] {} divnav/{} ({})", (*b)->isWriter() ? "writes" : "reads", name,
                 dataflow::toString(topic->kind()));
    set->bridges_.push_back(std::move(*b));
  }
  return set;
}

BridgeSet::~BridgeSet() { stop(0); }

Status BridgeSet::start() {
  bool any_reader = false;
  for (const auto& b : bridges_) any_reader = any_reader || !b->isWriter();
  send_stop_.store(false);
  for (const auto& lane : lanes_) {
    if (lane->writers.empty() || lane->thread.joinable()) continue;
    SendLane* l = lane.get();
    lane->thread = std::thread([this, l] { runSend(*l); });
  }
  if (!any_reader || thread_.joinable()) return Status::ok();
  const dds_entity_t ws = dds_create_waitset(participant_->handle());
  if (ws < 0) return dds::statusFromDds(ws, "dds_create_waitset");
  waitset_ = ws;
  const dds_entity_t guard = dds_create_guardcondition(participant_->handle());
  if (guard < 0) return dds::statusFromDds(guard, "dds_create_guardcondition");
  guard_ = guard;
  if (Status s = dds::statusFromDds(dds_waitset_attach(ws, guard, 0), "dds_waitset_attach"); !s) {
    return s;
  }
  for (std::size_t i = 0; i < bridges_.size(); ++i) {
    const dds_entity_t reader = bridges_[i]->readerHandle();
    if (reader <= 0) continue;
    const dds_entity_t rc = dds_create_readcondition(reader, DDS_ANY_STATE);
    if (rc < 0) return dds::statusFromDds(rc, "dds_create_readcondition");
    if (Status s = dds::statusFromDds(dds_waitset_attach(ws, rc, static_cast<dds_attach_t>(i + 1)),
                                      "dds_waitset_attach");
        !s) {
      return s;
    }
  }
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
  return Status::ok();
}

void BridgeSet::run() {
  dds_attach_t triggered[32];
  std::int64_t last_peer_check_ns = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    const dds_return_t n = dds_waitset_wait(waitset_, triggered, 32, DDS_MSECS(200));
    if (n < 0) {
      spdlog::error("[bridge] waitset failed: {}", dds::statusFromDds(n, "wait").toString());
      return;
    }
    if (stop_.load(std::memory_order_acquire)) break;
    // Drain every reader: cheap when empty, and no sample waits for its own wake-up.
    bool blocked = false;
    for (const auto& b : bridges_) {
      if (!b->isWriter()) blocked = b->drain() || blocked;
    }
    // A local topic out of buffers: its samples wait in DDS (the read condition stays triggered),
    // so poll instead of spinning on the waitset until the subscriber frees a buffer.
    if (blocked) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    // Deadline / liveliness statuses: every 200 ms at most (the waitset's timeout), not after
    // every sample.
    const std::int64_t now = dataflow::monotonicNowNs();
    if (now - last_peer_check_ns >= 200'000'000) {
      last_peer_check_ns = now;
      for (const auto& b : bridges_) {
        if (!b->isWriter()) b->checkPeers();
      }
    }
  }
}

void BridgeSet::runSend(SendLane& lane) {
  std::vector<TopicBridge*>& writers = lane.writers;
  for (;;) {
    // The count before draining: a publish after this point wakes the next wait at once.
    const std::uint32_t seen = lane.wake.current();
    // Small messages first (by the size of each topic's last message): a pose or a query set
    // queued with a 2 MB frame does not wait for the frame's write. An insertion sort: stable
    // (topics of one size keep their order), in place (std::stable_sort would allocate), and
    // the dozen writers are nearly sorted from the last pass. (A lane of its own: one writer.)
    for (std::size_t i = 1; i < writers.size(); ++i) {
      TopicBridge* b = writers[i];
      std::size_t j = i;
      for (; j > 0 && writers[j - 1]->lastSentBytes() > b->lastSentBytes(); --j) {
        writers[j] = writers[j - 1];
      }
      writers[j] = b;
    }
    for (TopicBridge* b : writers) b->sendQueued();
    // acquire: pairs with stop()'s release; the final drain above ran after every publish
    // that happened before stop() (the stage threads are joined first).
    if (send_stop_.load(std::memory_order_acquire)) {
      for (TopicBridge* b : writers) b->releaseHeld();
      break;
    }
    std::int64_t until = dataflow::monotonicNowNs() + 200'000'000;
    for (TopicBridge* b : writers) until = std::min(until, b->nextDueNs());
    (void)lane.wake.waitChangedUntilNs(seen, until, &send_stop_);
  }
}

void BridgeSet::stop(std::int64_t flush_timeout_ms) {
  send_stop_.store(true, std::memory_order_release);
  for (const auto& lane : lanes_) {
    if (!lane->thread.joinable()) continue;
    lane->wake.notify();
    lane->thread.join();
  }
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    if (guard_ > 0) (void)dds_set_guardcondition(guard_, true);
    thread_.join();
  }
  if (waitset_ > 0) {
    (void)dds_delete(waitset_);
    waitset_ = 0;
  }
  if (guard_ > 0) {
    (void)dds_delete(guard_);
    guard_ = 0;
  }
  if (flush_timeout_ms > 0) {
    for (const auto& b : bridges_) {
      if (b->isWriter()) (void)b->flush(flush_timeout_ms);
    }
  }
}

const TopicBridge* BridgeSet::find(const std::string& topic) const noexcept {
  for (const auto& b : bridges_) {
    if (b->topic() == topic) return b.get();
  }
  return nullptr;
}

std::size_t BridgeSet::sendThreads() const noexcept {
  std::size_t n = 0;
  for (const auto& lane : lanes_) n += lane->thread.joinable() ? 1 : 0;
  return n;
}

std::uint64_t BridgeSet::totalRejected() const noexcept {
  std::uint64_t n = 0;
  for (const auto& b : bridges_) n += b->stats().rejected.load(std::memory_order_relaxed);
  return n;
}

}  // namespace divnav::bridge
