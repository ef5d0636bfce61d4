#include "recorded_stream.hpp"

#include <unistd.h>

#include <map>
#include <optional>

#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/serialized.hpp"
#include "divnav/mcap/mcap_reader.hpp"

namespace divnav::cli {

namespace {

/// Decodes one recorded sample of topic type Idl into `out` with the topic's codec.
template <typename Codec>
Status decodeInto(const dds::Topic<typename Codec::Idl>& topic, const mcap::MessageView& m,
                  typename Codec::Msg& out) {
  dds::Sample<typename Codec::Idl> sample;
  if (Status s = dds::deserializeSample(topic, m.data, m.size, sample.get()); !s) return s;
  Codec codec;
  Expected<bool> done = codec.decode(sample.get(), out);
  if (!done) return done.status();
  if (!*done) return Status(ErrorCode::kInvalidArgument, "a partial sample");
  return Status::ok();
}

}  // namespace

Expected<std::vector<RecordedFrame>> loadRecordedFrames(const std::string& path,
                                                        const std::string& cyclone_xml,
                                                        int max_frames) {
  auto reader = mcap::Reader::open(path);
  if (!reader) return reader.status();
  // A domain of our own (nothing is sent: topics only, for their types).
  const auto domain_id = static_cast<dds_domainid_t>(201 + (::getpid() % 30));
  auto domain = dds::Domain::create(domain_id, cyclone_xml);
  if (!domain) return domain.status();
  auto p = dds::Participant::create(domain_id);
  if (!p) return p.status();
  auto obs_t = dds::Topic<divnav_msg_Observation>::create(*p, "divnav/observation");
  auto patch_t = dds::Topic<divnav_msg_PatchEmbeddings>::create(*p, "divnav/patch_embeddings");
  auto pose_t = dds::Topic<divnav_msg_Pose>::create(*p, "divnav/pose");
  if (!obs_t || !patch_t || !pose_t) {
    return !obs_t ? obs_t.status() : !patch_t ? patch_t.status() : pose_t.status();
  }
  struct Parts {
    std::optional<dataflow::ObservationMsg> obs;
    std::optional<dataflow::PatchEmbeddingsMsg> patches;
    std::optional<dataflow::PoseMsg> pose;
  };
  std::map<std::uint64_t, Parts> parts;
  std::vector<RecordedFrame> frames;
  mcap::MessageView m;
  while (static_cast<int>(frames.size()) < max_frames) {
    auto got = (*reader)->next(m);
    if (!got) return got.status();
    if (!*got) break;
    const std::string& topic = (*reader)->channels().at(m.channel_id).topic;
    Status s = Status::ok();
    std::uint64_t seq = 0;
    if (topic == "divnav/observation") {
      dataflow::ObservationMsg o;
      s = decodeInto<bridge::ObservationCodec>(*obs_t, m, o);
      seq = o.header.source_seq;
      if (s) parts[seq].obs = std::move(o);
    } else if (topic == "divnav/patch_embeddings") {
      dataflow::PatchEmbeddingsMsg e;
      s = decodeInto<bridge::PatchEmbeddingsCodec>(*patch_t, m, e);
      seq = e.header.source_seq;
      if (s) parts[seq].patches = std::move(e);
    } else if (topic == "divnav/pose") {
      dataflow::PoseMsg q;
      s = decodeInto<bridge::PoseCodec>(*pose_t, m, q);
      seq = q.header.source_seq;
      if (s) parts[seq].pose = std::move(q);
    } else {
      continue;
    }
    if (!s) {
      return Status(s.code(),
                    "'" + path + "': a " + topic + " sample does not decode: " + s.message());
    }
    auto it = parts.find(seq);
    if (it != parts.end() && it->second.obs && it->second.patches && it->second.pose) {
      frames.push_back({std::move(*it->second.obs), std::move(*it->second.patches),
                        std::move(*it->second.pose)});
      parts.erase(it);
    }
  }
  if (frames.empty()) {
    return Status(ErrorCode::kInvalidArgument,
                  "'" + path +
                      "' has no whole frame (observation, patch_embeddings and pose of one "
                      "source frame): record those topics (divnav demo --record)");
  }
  return frames;
}

}  // namespace divnav::cli
