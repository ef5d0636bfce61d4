// Codec parts every family uses: the header and the decomposition.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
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

// The IDL enum lists the C++ enumerators in their order (the codec casts between them).
static_assert(divnav_msg_RELATION_PROXIMITY == static_cast<int>(RelationKind::kProximity) &&
              divnav_msg_RELATION_NEGATIVE_CONTAINMENT ==
                  static_cast<int>(RelationKind::kNegativeContainment) &&
              divnav_msg_RELATION_NEGATIVE_PROXIMITY ==
                  static_cast<int>(RelationKind::kNegativeProximity) &&
              divnav_msg_RELATION_FAR_FROM == static_cast<int>(RelationKind::kFarFrom) &&
              divnav_msg_RELATION_BETWEEN == static_cast<int>(RelationKind::kBetween) &&
              divnav_msg_RELATION_DIRECTIONAL == static_cast<int>(RelationKind::kDirectional) &&
              divnav_msg_RELATION_OTHER == static_cast<int>(RelationKind::kOther) &&
              kAllRelationKinds.size() == divnav_msg_RELATION_OTHER + 1);

namespace {

/// RelationConstraint::radius_m on the wire: a negative value means "not stated".
constexpr float kRadiusNotStated = -1.0f;

bool statedRadiusOk(float r) noexcept { return std::isfinite(r) && r > 0.0f; }

}  // namespace

Status toDecomposition(const Decomposition& in, DecompositionScratch& sc,
                       divnav_msg_Decomposition& out) {
  if (in.targets.size() > divnav_msg_kMaxQueries || in.query_set.size() > divnav_msg_kMaxQueries ||
      in.dropped.size() > divnav_msg_kMaxQueries || in.relations.size() > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "decomposition: more than kMaxQueries entries");
  }
  if (Status s = putStr(out.instruction, in.instruction, "decomposition.instruction"); !s) return s;
  if (Status s = putStr(out.primary, in.primary, "decomposition.primary"); !s) return s;
  if (Status s = putStr(out.source, in.source, "decomposition.source"); !s) return s;
  if (Status s = putStr(out.not_understood_reason, in.not_understood_reason,
                        "decomposition.not_understood_reason");
      !s) {
    return s;
  }
  out.understood = in.understood;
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
  sc.relations.resize(in.relations.size());
  sc.related.resize(in.relations.size());
  for (std::size_t i = 0; i < in.relations.size(); ++i) {
    const RelationConstraint& r = in.relations[i];
    divnav_msg_RelationConstraint& o = sc.relations[i];
    if (r.related.empty() || r.related.size() > 2) {
      return err(ErrorCode::kOutOfRange, "relation: " + std::to_string(r.related.size()) +
                                             " related texts (1 or 2 allowed)");
    }
    if (r.radius_m && !statedRadiusOk(*r.radius_m)) {
      return err(ErrorCode::kOutOfRange, "relation: a stated radius must be finite and > 0");
    }
    o.kind = static_cast<divnav_msg_RelationKind>(static_cast<int>(r.kind));
    if (Status s = putStr(o.relation, r.relation, "relation.relation"); !s) return s;
    sc.related[i].resize(r.related.size());
    for (std::size_t k = 0; k < r.related.size(); ++k) {
      if (Status s = putStr(sc.related[i][k].text, r.related[k], "relation.related"); !s) return s;
    }
    dds::lend(o.related, sc.related[i]);
    o.radius_m = r.radius_m ? *r.radius_m : kRadiusNotStated;
    o.mapped = r.mapped;
  }
  dds::lend(out.targets, sc.targets);
  dds::lend(out.query_set, sc.query_set);
  dds::lend(out.dropped, sc.dropped);
  dds::lend(out.relations, sc.relations);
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
  const auto relations = dds::view(in.relations);
  out.relations.resize(relations.size());
  for (std::size_t i = 0; i < relations.size(); ++i) {
    const divnav_msg_RelationConstraint& r = relations[i];
    if (enumBits(r.kind) > divnav_msg_RELATION_OTHER) {
      return err(ErrorCode::kOutOfRange, "decomposition: relation kind out of range");
    }
    const auto related = dds::view(r.related);
    if (related.empty() || related.size() > 2) {
      return err(ErrorCode::kOutOfRange, "decomposition: relation " + std::to_string(i) + " has " +
                                             std::to_string(related.size()) +
                                             " related texts (1 or 2 allowed)");
    }
    // Negative: not stated; anything else is a stated radius and must be finite and > 0.
    const bool stated = !(std::isfinite(r.radius_m) && r.radius_m < 0.0f);
    if (stated && !statedRadiusOk(r.radius_m)) {
      return err(ErrorCode::kOutOfRange,
                 "decomposition: relation radius_m " + std::to_string(r.radius_m) +
                     " (a stated radius is finite and > 0; negative: not stated)");
    }
    RelationConstraint& o = out.relations[i];
    o.kind = static_cast<RelationKind>(enumBits(r.kind));
    o.relation = getStr(r.relation);
    o.related.resize(related.size());
    for (std::size_t k = 0; k < related.size(); ++k) o.related[k] = getStr(related[k]);
    o.radius_m = stated ? std::optional<float>(r.radius_m) : std::nullopt;
    o.mapped = r.mapped;
  }
  out.understood = in.understood;
  out.not_understood_reason = getStr(in.not_understood_reason);
  return Status::ok();
}

}  // namespace divnav::bridge
