#include "divnav/record/replayer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/dds/serialized.hpp"
#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/record/ros2_catalog.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::record {

namespace {

struct Out {
  std::string topic;
  const dds_topic_descriptor_t* descriptor = nullptr;
  dds_entity_t dds_topic = 0;
  dds_entity_t writer = 0;
  void* sample = nullptr;  ///< decoded into, reused (its strings and sequences grow as needed)
  std::uint64_t count = 0;
  /// ROS 2 types whose first field is a std_msgs/Header (the sample starts with it), and
  /// tf2_msgs/TFMessage (a header per transform): what --restamp moves.
  bool header_first = false;
  bool tf_message = false;
  ~Out() {
    if (sample != nullptr) dds_sample_free(sample, descriptor, DDS_FREE_ALL);
    if (writer > 0) dds_delete(writer);
    if (dds_topic > 0) dds_delete(dds_topic);
  }
};

struct Writers {
  std::map<std::uint16_t, std::unique_ptr<Out>> by_channel;
};

}  // namespace

Expected<ReplayResult> replay(const dds::Participant& participant, const ReplayOptions& o,
                              const std::atomic<bool>* stop) {
  if (!o.max_speed && !(o.rate > 0.0)) {
    return Status(ErrorCode::kInvalidArgument, "replay: --rate must be > 0 (or --max)");
  }
  auto reader = mcap::Reader::open(o.in_path);
  if (!reader) return reader.status();
  const std::vector<bridge::WireTopic> wire = bridge::wireTopics();
  ReplayResult result;
  Writers writers;
  std::map<std::uint16_t, bool> decided;                    // channel -> replayed?
  std::map<std::uint16_t, mcap::Channel> pending_channels;  // read ahead, not yet by `reader`
  std::map<std::uint16_t, mcap::Schema> pending_schemas;
  bridge::BridgeOptions bo;

  // A channel's writer, made the first time one of its messages comes.
  auto writerFor = [&](std::uint16_t channel) -> Expected<Out*> {
    if (auto it = decided.find(channel); it != decided.end()) {
      return it->second ? writers.by_channel.at(channel).get() : nullptr;
    }
    const auto known = (*reader)->channels().find(channel);
    const mcap::Channel& ch =
        known != (*reader)->channels().end() ? known->second : pending_channels.at(channel);
    decided[channel] = false;
    const mcap::Schema* schema = nullptr;
    if (auto s = (*reader)->schemas().find(ch.schema_id); s != (*reader)->schemas().end()) {
      schema = &s->second;
    } else if (auto p = pending_schemas.find(ch.schema_id); p != pending_schemas.end()) {
      schema = &p->second;
    }
    const std::string schema_name = schema == nullptr ? "(no schema)" : schema->name;
    const std::string schema_encoding = schema == nullptr ? "" : schema->encoding;
    // The pipeline's own topic of the same type, or a known ROS 2 type.
    const dds_topic_descriptor_t* desc = nullptr;
    std::string dds_name, short_name;
    dds::QosBuilder qos;
    bool header_first = false, tf_message = false;
    auto w = std::find_if(wire.begin(), wire.end(),
                          [&](const bridge::WireTopic& t) { return t.dds_name == ch.topic; });
    if (w != wire.end()) {
      if (ch.message_encoding != "cdr" || schema_name != w->type_name) {
        result.skipped[ch.topic] = "recorded as " + schema_name + " / " + ch.message_encoding +
                                   ", this build's type is " + w->type_name + " / cdr";
        return nullptr;
      }
      desc = w->descriptor;
      dds_name = w->dds_name;
      short_name = w->topic;
      qos = bridge::qosFor(w->kind, bo);
    } else if (const Ros2Type* t = findRos2Type(schema_name);
               t != nullptr && schema_encoding == "ros2msg" && ch.message_encoding == "cdr") {
      desc = t->descriptor;
      dds_name = ros2::ddsTopicOf(ch.topic);
      short_name = ch.topic;
      qos = dds::QosBuilder().reliable().keepLast(16).volatileDurability();
      header_first = t->ros2msg.rfind("std_msgs/Header header\n", 0) == 0;
      tf_message = t->name == "tf2_msgs/msg/TFMessage";
    } else {
      result.skipped[ch.topic] =
          "neither a topic of the pipeline nor a known ROS 2 type (" + schema_name + ")";
      return nullptr;
    }
    if (!o.topics.empty() &&
        std::find(o.topics.begin(), o.topics.end(), short_name) == o.topics.end() &&
        std::find(o.topics.begin(), o.topics.end(), dds_name) == o.topics.end()) {
      result.skipped[ch.topic] = "not asked for (--topics)";
      return nullptr;
    }
    auto out = std::make_unique<Out>();
    out->topic = short_name;
    out->descriptor = desc;
    out->header_first = header_first;
    out->tf_message = tf_message;
    out->dds_topic =
        dds_create_topic(participant.handle(), desc, dds_name.c_str(), nullptr, nullptr);
    if (out->dds_topic < 0) return dds::statusFromDds(out->dds_topic, "dds_create_topic");
    out->writer = dds_create_writer(participant.handle(), out->dds_topic, qos.get(), nullptr);
    if (out->writer < 0) return dds::statusFromDds(out->writer, "dds_create_writer");
    out->sample = dds_alloc(desc->m_size);
    // Discovery: a writer that sends before its readers matched sends to nobody.
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration<double>(std::max(0.0, o.discovery_wait_s));
    while (std::chrono::steady_clock::now() < until && !(stop && stop->load())) {
      dds_publication_matched_status_t st{};
      if (dds_get_publication_matched_status(out->writer, &st) >= 0 && st.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    decided[channel] = true;
    Out* raw = out.get();
    writers.by_channel[channel] = std::move(out);
    return raw;
  };

  // Every channel's writer before the first sample, each matched to its readers; then a moment
  // for the readers to learn of the writers too (discovery is not symmetric: a volatile reader
  // that has not matched a writer yet drops what it sends, and a first frame would be lost).
  // The channels defined before the first message (a recorder defines them all at its start) are
  // known once a second reader has read that message; later ones get their writer when they come.
  bool any = false;
  {
    auto ahead = mcap::Reader::open(o.in_path);
    if (!ahead) return ahead.status();
    mcap::MessageView first_message;
    if (auto got = (*ahead)->next(first_message); !got) return got.status();
    pending_channels = (*ahead)->channels();
    pending_schemas = (*ahead)->schemas();
    for (const auto& [id, ch] : pending_channels) {
      auto w = writerFor(id);
      if (!w) return w.status();
      any = any || *w != nullptr;
    }
  }
  if (any && o.discovery_wait_s > 0.0 && !(stop && stop->load())) {
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.5, o.discovery_wait_s)));
  }
  const std::int64_t t0 = runtime::monotonicNowNs();
  std::int64_t wall0 = 0;
  std::int64_t realtime0 = 0;  // CLOCK_REALTIME at the first message (--restamp)
  std::uint64_t log0 = 0, log_last = 0;
  bool first = true;
  mcap::MessageView m;
  for (;;) {
    if (stop && stop->load()) break;
    auto got = (*reader)->next(m);
    if (!got) return got.status();
    if (!*got) break;
    auto w = writerFor(m.channel_id);
    if (!w) return w.status();
    if (*w == nullptr) continue;
    if (first) {
      first = false;
      log0 = m.log_time;
      wall0 = runtime::monotonicNowNs();
      realtime0 = runtime::wallNowNs();
    }
    log_last = std::max(log_last, m.log_time);
    if (!o.max_speed && m.log_time > log0) {
      const auto due =
          wall0 + static_cast<std::int64_t>(static_cast<double>(m.log_time - log0) / o.rate);
      for (std::int64_t now = runtime::monotonicNowNs(); now < due && !(stop && stop->load());
           now = runtime::monotonicNowNs()) {
        std::this_thread::sleep_for(
            std::chrono::nanoseconds(std::min<std::int64_t>(due - now, 50'000'000)));
      }
    }
    // Decoded here (and so checked against the type, as a reader would), then written.
    if (Status st = dds::deserializeSample((*w)->dds_topic, *(*w)->descriptor, m.data, m.size,
                                           (*w)->sample);
        !st) {
      if (++result.rejected <= 5) {
        spdlog::warn("replay: a {}-byte sample on {} is not sent: {}", m.size, (*w)->topic,
                     st.message());
      }
      continue;
    }
    if (o.restamp) {
      // Header stamps as if recorded now: moved with the replay's pace.
      const auto moved = [&](builtin_interfaces_msg_dds__Time_& t) {
        const double since_first_s =
            static_cast<double>(ros2::stampNs(t)) / 1e9 - static_cast<double>(log0) / 1e9;
        const std::int64_t ns =
            realtime0 + static_cast<std::int64_t>(
                            std::llround(since_first_s * 1e9 / (o.max_speed ? 1.0 : o.rate)));
        t = ros2::rosTime(ns);
      };
      if ((*w)->header_first) {
        moved(static_cast<std_msgs_msg_dds__Header_*>((*w)->sample)->stamp);
      } else if ((*w)->tf_message) {
        auto* tf = static_cast<tf2_msgs_msg_dds__TFMessage_*>((*w)->sample);
        for (std::uint32_t i = 0; i < tf->transforms._length; ++i) {
          moved(tf->transforms._buffer[i].header.stamp);
        }
      }
    }
    if (dds_return_t rc = dds_write((*w)->writer, (*w)->sample); rc < 0) {
      return dds::statusFromDds(rc, "dds_write " + (*w)->topic);
    }
    ++(*w)->count;
  }
  for (const auto& [id, out] : writers.by_channel) {
    result.published[out->topic] = out->count;
    (void)dds_wait_for_acks(out->writer, DDS_SECS(2));
  }
  result.seconds = static_cast<double>(runtime::monotonicNowNs() - t0) / 1e9;
  result.recorded_seconds = static_cast<double>(log_last - log0) / 1e9;
  return result;
}

}  // namespace divnav::record
