// Codec parts every family uses: the header and the decomposition.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec_support.hpp"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::bridge {

using namespace dataflow;
using namespace detail;

void toHeader(const MsgHeader& in, divnav_msg_Header& out) noexcept {
  out.source_stamp_ns = in.source_stamp_ns;
  out.source_seq = in.source_seq;
  out.seq = in.seq;
  out.publish_ns = in.publish_ns;
  out.query_epoch = in.query_epoch;
  out.search_epoch = in.search_epoch;
  out.source_host = in.source_host;
  out.source_wall_ns = in.source_wall_ns;
  // First over DDS from this host: mark the stamp with the host and its shared-clock value.
  if (in.source_host == 0 && in.source_stamp_ns != 0) {
    if (const std::uint64_t host = runtime::localHostId(); host != 0) {
      out.source_host = host;
      out.source_wall_ns = runtime::monotonicToWallNs(in.source_stamp_ns);
    }
  }
}

void fromHeader(const divnav_msg_Header& in, MsgHeader& out) noexcept {
  out.source_stamp_ns = in.source_stamp_ns;
  out.source_seq = in.source_seq;
  out.seq = in.seq;  // overwritten by the local publish
  out.publish_ns = in.publish_ns;
  out.query_epoch = in.query_epoch;
  out.search_epoch = in.search_epoch;
  out.source_host = in.source_host;
  out.source_wall_ns = in.source_wall_ns;
}

// ---- decomposition ----------------------------------------------------------------------------

Status toDecomposition(const Decomposition& in, DecompositionScratch& sc,
                       divnav_msg_Decomposition& out) {
  if (in.targets.size() > divnav_msg_kMaxQueries || in.query_set.size() > divnav_msg_kMaxQueries ||
      in.dropped.size() > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "decomposition: more than kMaxQueries entries");
  }
  if (Status s = putStr(out.instruction, in.instruction, "decomposition.instruction"); !s) return s;
  if (Status s = putStr(out.primary, in.primary, "decomposition.primary"); !s) return s;
  if (Status s = putStr(out.source, in.source, "decomposition.source"); !s) return s;
  sc.targets.resize(in.targets.size());
  sc.attributes.resize(in.targets.size());
  for (std::size_t i = 0; i < in.targets.size(); ++i) {
    const DecomposedTarget& t = in.targets[i];
    divnav_msg_DecomposedTarget& o = sc.targets[i];
    if (Status s = putStr(o.phrase, t.text, "target.text"); !s) return s;
    if (Status s = putStr(o.relation, t.relation, "target.relation"); !s) return s;
    o.kind = static_cast<divnav_msg_TargetKind>(static_cast<int>(t.kind));
    o.is_primary = t.is_primary;
    o.proximity = t.proximity;
    if (t.attributes.size() > divnav_msg_kMaxQueries) {
      return err(ErrorCode::kOutOfRange, "target.attributes: too many");
    }
    sc.attributes[i].resize(t.attributes.size());
    for (std::size_t a = 0; a < t.attributes.size(); ++a) {
      if (Status s = putStr(sc.attributes[i][a].text, t.attributes[a], "target.attribute"); !s)
        return s;
    }
    dds::lend(o.attributes, sc.attributes[i]);
  }
  sc.query_set.resize(in.query_set.size());
  for (std::size_t i = 0; i < in.query_set.size(); ++i) {
    if (Status s = putStr(sc.query_set[i].text, in.query_set[i], "decomposition.query_set"); !s) {
      return s;
    }
  }
  sc.dropped.resize(in.dropped.size());
  for (std::size_t i = 0; i < in.dropped.size(); ++i) {
    if (Status s = putStr(sc.dropped[i].text, in.dropped[i].text, "dropped.text"); !s) return s;
    if (Status s = putStr(sc.dropped[i].reason, in.dropped[i].reason, "dropped.reason"); !s) {
      return s;
    }
  }
  dds::lend(out.targets, sc.targets);
  dds::lend(out.query_set, sc.query_set);
  dds::lend(out.dropped, sc.dropped);
  return Status::ok();
}

Status fromDecomposition(const divnav_msg_Decomposition& in, Decomposition& out) {
  out.instruction = getStr(in.instruction);
  out.primary = getStr(in.primary);
  out.source = getStr(in.source);
  const auto targets = dds::view(in.targets);
  out.targets.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const divnav_msg_DecomposedTarget& t = targets[i];
    if (enumBits(t.kind) > divnav_msg_TARGET_IMPLIED) {
      return err(ErrorCode::kOutOfRange, "decomposition: target kind out of range");
    }
    DecomposedTarget& o = out.targets[i];
    o.text = getStr(t.phrase);
    o.relation = getStr(t.relation);
    o.kind = static_cast<TargetKind>(enumBits(t.kind));
    o.is_primary = t.is_primary;
    o.proximity = t.proximity;
    const auto attrs = dds::view(t.attributes);
    o.attributes.resize(attrs.size());
    for (std::size_t a = 0; a < attrs.size(); ++a) o.attributes[a] = getStr(attrs[a]);
  }
  const auto qs = dds::view(in.query_set);
  out.query_set.resize(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) out.query_set[i] = getStr(qs[i]);
  const auto dropped = dds::view(in.dropped);
  out.dropped.resize(dropped.size());
  for (std::size_t i = 0; i < dropped.size(); ++i) {
    out.dropped[i].text = getStr(dropped[i].text);
    out.dropped[i].reason = getStr(dropped[i].reason);
  }
  return Status::ok();
}

}  // namespace divnav::bridge
