#include "divnav/record/replayer.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::record {

namespace {

struct Out {
  std::string topic;
  dds_entity_t dds_topic = 0;
  dds_entity_t writer = 0;
  const ddsi_sertype* sertype = nullptr;
  std::uint64_t count = 0;
};

struct Writers {
  std::map<std::uint16_t, std::unique_ptr<Out>> by_channel;
  ~Writers() {
    for (auto& [id, o] : by_channel) {
      if (o && o->writer > 0) dds_delete(o->writer);
      if (o && o->dds_topic > 0) dds_delete(o->dds_topic);
    }
  }
};

/// The sertype Cyclone uses for `desc` in this participant's domain. Cyclone 0.10.2's C API has no
/// call that returns a topic's sertype, but every serdata carries its type, and topics of one
/// type share one sertype in a domain: so one zeroed sample is written on a scratch topic of the
/// same type to a local reader (delivered synchronously, never seen by another process: the
/// scratch topic has no other readers), and the sertype is taken from the serdata it yields.
Expected<const ddsi_sertype*> sertypeOf(const dds::Participant& participant,
                                        const dds_topic_descriptor_t* desc) {
  const std::string name = std::string("divnav/__sertype_probe_") +
                           std::to_string(reinterpret_cast<std::uintptr_t>(desc));
  const dds_entity_t topic =
      dds_create_topic(participant.handle(), desc, name.c_str(), nullptr, nullptr);
  if (topic < 0) return dds::statusFromDds(topic, "dds_create_topic (probe)");
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t rd = dds_create_reader(participant.handle(), topic, q, nullptr);
  const dds_entity_t wr = dds_create_writer(participant.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  Expected<const ddsi_sertype*> out = Status(ErrorCode::kInternal, "no sample came back");
  std::vector<unsigned char> zero(desc->m_size, 0);
  if (rd < 0 || wr < 0) {
    out = dds::statusFromDds(rd < 0 ? rd : wr, "probe reader/writer");
  } else if (dds_return_t rc = dds_write(wr, zero.data()); rc < 0) {
    out = dds::statusFromDds(rc, "dds_write (probe)");
  } else {
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info{};
    if (dds_takecdr(rd, &sd, 1, &info, DDS_ANY_STATE) == 1 && sd != nullptr) {
      out = sd->type;
      ddsi_serdata_unref(sd);
    }
  }
  dds_delete(topic);  // with its reader and writer
  return out;
}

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
    auto w = std::find_if(wire.begin(), wire.end(),
                          [&](const bridge::WireTopic& t) { return t.dds_name == ch.topic; });
    if (w == wire.end()) {
      result.skipped[ch.topic] = "not a topic of the pipeline";
      return nullptr;
    }
    if (!o.topics.empty() &&
        std::find(o.topics.begin(), o.topics.end(), w->topic) == o.topics.end() &&
        std::find(o.topics.begin(), o.topics.end(), w->dds_name) == o.topics.end()) {
      result.skipped[ch.topic] = "not asked for (--topics)";
      return nullptr;
    }
    const auto& schemas = (*reader)->schemas();
    auto s = schemas.find(ch.schema_id);
    if (ch.message_encoding != "cdr" || s == schemas.end() || s->second.name != w->type_name) {
      result.skipped[ch.topic] =
          "recorded as " + (s == schemas.end() ? std::string("(no schema)") : s->second.name) +
          " / " + ch.message_encoding + ", this build's type is " + w->type_name + " / cdr";
      return nullptr;
    }
    auto out = std::make_unique<Out>();
    out->topic = w->topic;
    out->dds_topic = dds_create_topic(participant.handle(), w->descriptor, w->dds_name.c_str(),
                                      nullptr, nullptr);
    if (out->dds_topic < 0) return dds::statusFromDds(out->dds_topic, "dds_create_topic");
    const dds::QosBuilder qos = bridge::qosFor(w->kind, bo);
    out->writer = dds_create_writer(participant.handle(), out->dds_topic, qos.get(), nullptr);
    if (out->writer < 0) return dds::statusFromDds(out->writer, "dds_create_writer");
    auto type = sertypeOf(participant, w->descriptor);
    if (!type) return type.status();
    out->sertype = *type;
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
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(m.data);
    iov.iov_len = static_cast<ddsrt_iov_len_t>(m.size);
    ddsi_serdata* sd =
        m.size >= 4 ? ddsi_serdata_from_ser_iov((*w)->sertype, SDK_DATA, 1, &iov, m.size) : nullptr;
    if (sd == nullptr) {
      if (++result.rejected <= 5) {
        spdlog::warn("replay: a {}-byte sample on {} is not a valid {} sample; not sent", m.size,
                     (*w)->topic, (*w)->topic);
      }
      continue;
    }
    if (dds_return_t rc = dds_writecdr((*w)->writer, sd); rc < 0) {
      return dds::statusFromDds(rc, "dds_writecdr " + (*w)->topic);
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
