#include "divnav/record/recorder.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "divnav/bridge/bridge.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/record/ros2_catalog.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::record {

struct Recorder::Channel {
  std::string topic;
  std::uint16_t id = 0;
  dds_entity_t dds_topic = 0;
  dds_entity_t reader = 0;
  dds_entity_t condition = 0;
  std::uint32_t sequence = 0;
  std::uint64_t count = 0;
};

Expected<std::unique_ptr<Recorder>> Recorder::start(const dds::Participant& participant,
                                                    const RecordOptions& o) {
  const std::vector<bridge::WireTopic> all = bridge::wireTopics();
  std::vector<const bridge::WireTopic*> chosen;
  for (const std::string& t : o.topics) {
    auto it = std::find_if(all.begin(), all.end(),
                           [&](const auto& w) { return w.topic == t || w.dds_name == t; });
    if (it == all.end()) {
      std::string names;
      for (const auto& w : all) names += (names.empty() ? "" : ", ") + w.topic;
      return Status(ErrorCode::kInvalidArgument,
                    "record: '" + t + "' is not a topic of the pipeline (" + names + ")");
    }
    chosen.push_back(&*it);
  }
  if (o.topics.empty() && o.ros2_topics.empty()) {
    for (const auto& w : all) chosen.push_back(&w);
  }
  struct Ros2Pick {
    std::string name;
    const Ros2Type* type;
  };
  std::vector<Ros2Pick> ros2;
  for (const std::string& spec : o.ros2_topics) {
    const auto eq = spec.find('=');
    const Ros2Type* type = eq == std::string::npos ? nullptr : findRos2Type(spec.substr(eq + 1));
    if (type == nullptr || eq == 0) {
      std::string names;
      for (const Ros2Type& t : ros2Types()) names += (names.empty() ? "" : ", ") + t.name;
      return Status(
          ErrorCode::kInvalidArgument,
          "record: '" + spec + "' is not NAME=TYPE with a known ROS 2 type (" + names + ")");
    }
    ros2.push_back({spec.substr(0, eq), type});
  }
  mcap::WriterOptions wo;
  wo.profile = chosen.empty() && !ros2.empty() ? "ros2" : "";
  wo.compression = o.compression;
  wo.chunk_size = o.chunk_size;
  wo.library = "divnav record";
  auto writer = mcap::Writer::open(o.out_path, wo);
  if (!writer) return writer.status();
  std::unique_ptr<Recorder> r(new Recorder());
  r->writer_ = std::move(*writer);
  const std::string idl = divnavIdlText();
  const std::vector<std::uint8_t> idl_bytes(idl.begin(), idl.end());
  r->waitset_ = dds_create_waitset(participant.handle());
  if (r->waitset_ < 0) return dds::statusFromDds(r->waitset_, "dds_create_waitset");
  r->guard_ = dds_create_guardcondition(participant.handle());
  if (r->guard_ < 0) return dds::statusFromDds(r->guard_, "dds_create_guardcondition");
  if (dds_return_t rc = dds_waitset_attach(r->waitset_, r->guard_, 0); rc < 0) {
    return dds::statusFromDds(rc, "dds_waitset_attach");
  }
  bridge::BridgeOptions bo;
  for (const bridge::WireTopic* w : chosen) {
    auto schema = r->writer_->addSchema(w->type_name, "omgidl", idl_bytes);
    if (!schema) return schema.status();
    auto id = r->writer_->addChannel(*schema, w->dds_name, "cdr",
                                     {{"qos", std::string(dataflow::toString(w->kind))}});
    if (!id) return id.status();
    // The bridges' own QoS, so that every writer of the pipeline matches (durable state: the
    // history too), but keep-all: a recorder keeps every sample it was sent, newest-only topics
    // included.
    const dds::QosBuilder qos = bridge::qosFor(w->kind, bo);
    dds_qos_t* q = dds_create_qos();
    dds_copy_qos(q, qos.get());
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    const Status s = r->addReader(participant, w->topic, *id, w->descriptor, w->dds_name, q);
    dds_delete_qos(q);
    if (!s) return s;
  }
  for (const Ros2Pick& pick : ros2) {
    const std::vector<std::uint8_t> text(pick.type->ros2msg.begin(), pick.type->ros2msg.end());
    auto schema = r->writer_->addSchema(pick.type->name, "ros2msg", text);
    if (!schema) return schema.status();
    auto id = r->writer_->addChannel(*schema, pick.name, "cdr", {{"offered_qos_profiles", ""}});
    if (!id) return id.status();
    // Best effort keep-all: matches sensor-data and reliable publishers alike.
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    const Status s = r->addReader(participant, pick.name, *id, pick.type->descriptor,
                                  ros2::ddsTopicOf(pick.name), q);
    dds_delete_qos(q);
    if (!s) return s;
  }
  r->start_ns_ = runtime::monotonicNowNs();
  r->thread_ = std::thread([p = r.get()] { p->run(); });
  return r;
}

Status Recorder::addReader(const dds::Participant& participant, const std::string& topic,
                           std::uint16_t channel_id, const dds_topic_descriptor_t* descriptor,
                           const std::string& dds_name, const dds_qos_t* qos) {
  auto c = std::make_unique<Channel>();
  c->topic = topic;
  c->id = channel_id;
  // Owned by the channel from here on: the destructor deletes what was made.
  Channel& ch = *c;
  channels_.push_back(std::move(c));
  ch.dds_topic =
      dds_create_topic(participant.handle(), descriptor, dds_name.c_str(), nullptr, nullptr);
  if (ch.dds_topic < 0) return dds::statusFromDds(ch.dds_topic, "dds_create_topic " + dds_name);
  ch.reader = dds_create_reader(participant.handle(), ch.dds_topic, qos, nullptr);
  if (ch.reader < 0) return dds::statusFromDds(ch.reader, "dds_create_reader " + dds_name);
  ch.condition = dds_create_readcondition(ch.reader, DDS_ANY_STATE);
  if (ch.condition < 0) return dds::statusFromDds(ch.condition, "dds_create_readcondition");
  if (dds_return_t rc = dds_waitset_attach(waitset_, ch.condition, 0); rc < 0) {
    return dds::statusFromDds(rc, "dds_waitset_attach");
  }
  return Status::ok();
}

Status Recorder::drainAll() {
  std::vector<unsigned char> buf;
  for (auto& c : channels_) {
    for (;;) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t info{};
      const dds_return_t n = dds_takecdr(c->reader, &sd, 1, &info, DDS_ANY_STATE);
      if (n < 0) return dds::statusFromDds(n, "dds_takecdr " + c->topic);
      if (n == 0) break;
      if (info.valid_data) {
        const std::uint32_t size = ddsi_serdata_size(sd);
        buf.resize(size);
        ddsi_serdata_to_ser(sd, 0, size, buf.data());
        const auto now = static_cast<std::uint64_t>(runtime::wallNowNs());
        const auto pub =
            info.source_timestamp > 0 ? static_cast<std::uint64_t>(info.source_timestamp) : now;
        const Status s = writer_->write(c->id, ++c->sequence, now, pub, buf.data(), buf.size());
        if (!s) {
          ddsi_serdata_unref(sd);
          return s;
        }
        ++c->count;
        count_.fetch_add(1, std::memory_order_relaxed);
      }
      ddsi_serdata_unref(sd);
    }
  }
  return Status::ok();
}

void Recorder::run() {
  while (!stop_.load(std::memory_order_acquire)) {
    (void)dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(200));
    if (Status s = drainAll(); !s) {
      error_ = s;
      spdlog::error("record: {}", s.toString());
      return;
    }
  }
}

Expected<RecordResult> Recorder::stop() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    (void)dds_set_guardcondition(guard_, true);
    thread_.join();
    if (error_) error_ = drainAll();
  }
  RecordResult r;
  for (const auto& c : channels_) r.messages[c->topic] = c->count;
  r.seconds = static_cast<double>(runtime::monotonicNowNs() - start_ns_) / 1e9;
  Status closed = writer_ ? writer_->close() : Status::ok();
  if (writer_) r.bytes = writer_->bytesWritten();
  if (!error_) return error_;
  if (!closed) return closed;
  return r;
}

Recorder::~Recorder() {
  if (thread_.joinable()) (void)stop();
  for (auto& c : channels_) {
    if (c->reader > 0) dds_delete(c->reader);
    if (c->dds_topic > 0) dds_delete(c->dds_topic);
  }
  if (waitset_ > 0) dds_delete(waitset_);
  if (guard_ > 0) dds_delete(guard_);
}

}  // namespace divnav::record
