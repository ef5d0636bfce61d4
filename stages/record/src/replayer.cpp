#include "divnav/record/replayer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/dds/serialized.hpp"
#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/record/ros2_catalog.hpp"
#include "divnav/ros2/ros2_types.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::record {

namespace {

struct Out {
  std::string topic;
  const dds_topic_descriptor_t* descriptor = nullptr;
  dds_entity_t dds_topic = 0;
  dds_entity_t writer = 0;
  void* sample = nullptr;  ///< decoded into, reused (its strings and sequences grow as needed)
  std::uint64_t count = 0;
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
  std::map<std::uint16_t, bool> decided;  // channel -> replayed?
  bridge::BridgeOptions bo;

  // A channel's writer, made the first time one of its messages comes.
  auto writerFor = [&](std::uint16_t channel) -> Expected<Out*> {
    if (auto it = decided.find(channel); it != decided.end()) {
      return it->second ? writers.by_channel.at(channel).get() : nullptr;
    }
    const mcap::Channel& ch = (*reader)->channels().at(channel);
    decided[channel] = false;
    const auto& schemas = (*reader)->schemas();
    auto s = schemas.find(ch.schema_id);
    const std::string schema_name = s == schemas.end() ? "(no schema)" : s->second.name;
    const std::string schema_encoding = s == schemas.end() ? "" : s->second.encoding;
    // The pipeline's own topic of the same type, or a known ROS 2 type.
    const dds_topic_descriptor_t* desc = nullptr;
    std::string dds_name, short_name;
    dds::QosBuilder qos;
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

  const std::int64_t t0 = runtime::monotonicNowNs();
  std::int64_t wall0 = 0;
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
