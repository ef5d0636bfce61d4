// Codecs of the language topics: instruction, query set, validation request and result.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec_support.hpp"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/sequence.hpp"

namespace divnav::bridge {

using namespace dataflow;
using namespace detail;

// ---- instruction ------------------------------------------------------------------------------

Status InstructionCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  if (Status s = putStr(s_.text, m.text, "instruction.text"); !s) return s;
  s_.scope = static_cast<divnav_msg_QueryScope>(static_cast<int>(m.scope));
  s_.apply_relations = m.apply_relations;
  return write(s_);
}

Expected<bool> InstructionCodec::decode(const Idl& s, Msg& out) {
  if (enumBits(s.scope) > divnav_msg_QUERY_PRIMARY) {
    return err(ErrorCode::kOutOfRange, "instruction: query scope out of range");
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.text = getStr(s.text);  // untrusted: the decompose stage sanitises it
  out.scope = static_cast<QueryScope>(enumBits(s.scope));
  out.apply_relations = s.apply_relations;
  return true;
}

// ---- query set --------------------------------------------------------------------------------

Status QuerySetCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.texts.size() > divnav_msg_kMaxQueries || m.relation_texts.size() > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "query set: more than kMaxQueries texts");
  }
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  if (Status s = putStr(s_.instruction, m.instruction, "query_set.instruction"); !s) return s;
  texts_.resize(m.texts.size());
  kinds_.resize(m.texts.size());
  relations_.resize(m.texts.size());
  for (std::size_t i = 0; i < m.texts.size(); ++i) {
    if (Status s = putStr(texts_[i].text, m.texts[i], "query_set.texts"); !s) return s;
    kinds_[i] = divnav_msg_TARGET_EXPLICIT;
    relations_[i].text[0] = '\0';
    for (const DecomposedTarget& t : m.decomposition.targets) {
      if (t.text == m.texts[i]) {
        kinds_[i] = static_cast<divnav_msg_TargetKind>(static_cast<int>(t.kind));
        if (Status s = putStr(relations_[i].text, t.relation, "query_set.relations"); !s) return s;
        break;
      }
    }
  }
  dds::lend(s_.texts, texts_);
  dds::lend(s_.kinds, kinds_);
  dds::lend(s_.relations, relations_);
  s_.embedding_dim = static_cast<std::uint32_t>(std::max(0, m.embedding_dim));
  dds::lend(s_.embeddings, m.embeddings);
  relation_texts_.resize(m.relation_texts.size());
  for (std::size_t i = 0; i < m.relation_texts.size(); ++i) {
    if (Status s = putStr(relation_texts_[i].text, m.relation_texts[i], "query_set.relation_texts");
        !s) {
      return s;
    }
  }
  dds::lend(s_.relation_texts, relation_texts_);
  dds::lend(s_.relation_embeddings, m.relation_embeddings);
  s_.apply_relations = m.apply_relations;
  if (Status s = toDecomposition(m.decomposition, decomposition_, s_.decomposition); !s) return s;
  return write(s_);
}

Expected<bool> QuerySetCodec::decode(const Idl& s, Msg& out) {
  // embedding_dim 0 only with no texts at all (a decomposition that is not understood);
  // validate() below has the rest (1..16 texts when understood, none when not, unit norm).
  if (s.embedding_dim > divnav_msg_kMaxFeatureDim ||
      static_cast<std::uint64_t>(s.texts._length) * s.embedding_dim != s.embeddings._length) {
    return sizeErr("query set: embeddings are not texts x embedding_dim");
  }
  if (static_cast<std::uint64_t>(s.relation_texts._length) * s.embedding_dim !=
      s.relation_embeddings._length) {
    return sizeErr("query set: relation embeddings are not relation texts x embedding_dim");
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.instruction = getStr(s.instruction);
  const auto texts = dds::view(s.texts);
  out.texts.resize(texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) out.texts[i] = getStr(texts[i]);
  out.embedding_dim = static_cast<int>(s.embedding_dim);
  const auto e = dds::view(s.embeddings);
  out.embeddings.assign(e.begin(), e.end());
  const auto rtexts = dds::view(s.relation_texts);
  out.relation_texts.resize(rtexts.size());
  for (std::size_t i = 0; i < rtexts.size(); ++i) out.relation_texts[i] = getStr(rtexts[i]);
  const auto re = dds::view(s.relation_embeddings);
  out.relation_embeddings.assign(re.begin(), re.end());
  out.apply_relations = s.apply_relations;
  if (Status st = fromDecomposition(s.decomposition, out.decomposition); !st) return st;
  // 1..16 texts (none if not understood, with a reason), finite unit-norm embeddings.
  if (Status st = out.validate(); !st) return st;
  return true;
}

// ---- validation -------------------------------------------------------------------------------

Status ValidationRequestCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.request_id = m.request_id;
  s_.query_id = m.query_id;
  if (Status s = putStr(s_.instruction, m.instruction, "validation.instruction"); !s) return s;
  if (Status s = putStr(s_.primary, m.decomposition.primary, "validation.primary"); !s) return s;
  s_.width_px = static_cast<std::uint32_t>(std::max(0, m.width_px));
  s_.height_px = static_cast<std::uint32_t>(std::max(0, m.height_px));
  dds::lend(s_.rgb, m.rgb);
  dds::lend(s_.labels, m.labels);
  s_.box = divnav_msg_PixelBox{m.box.x_min_px, m.box.y_min_px, m.box.x_max_px, m.box.y_max_px};
  for (int k = 0; k < 3; ++k) s_.candidate_W[k] = m.candidate_W[k];
  if (Status s = toDecomposition(m.decomposition, decomposition_, s_.decomposition); !s) return s;
  return write(s_);
}

Expected<bool> ValidationRequestCodec::decode(const Idl& s, Msg& out) {
  const std::uint64_t n = static_cast<std::uint64_t>(s.width_px) * s.height_px;
  if (n > divnav_msg_kMaxImagePixels || (s.rgb._length != 0 && s.rgb._length != 3 * n) ||
      (s.labels._length != 0 && s.labels._length != n)) {
    return sizeErr("validation request: image arrays do not match width x height");
  }
  if (Status st = finite(std::span<const double>(s.candidate_W, 3), "candidate_W"); !st) return st;
  fromHeader(s.header, out.header);
  out.request_id = s.request_id;
  out.query_id = s.query_id;
  out.instruction = getStr(s.instruction);
  if (Status st = fromDecomposition(s.decomposition, out.decomposition); !st) return st;
  out.width_px = static_cast<int>(s.width_px);
  out.height_px = static_cast<int>(s.height_px);
  const auto rgb = dds::view(s.rgb);
  out.rgb.assign(rgb.begin(), rgb.end());
  const auto labels = dds::view(s.labels);
  out.labels.assign(labels.begin(), labels.end());
  out.box = PixelBox{s.box.x_min_px, s.box.y_min_px, s.box.x_max_px, s.box.y_max_px};
  for (int k = 0; k < 3; ++k) out.candidate_W[k] = s.candidate_W[k];
  return true;
}

Status ValidationResultCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.request_id = m.request_id;
  s_.query_id = m.query_id;
  s_.primary_present = m.primary_present;
  s_.constraint_holds = m.constraint_holds;
  if (Status s = putStr(s_.reason, m.reason, "validation.reason"); !s) return s;
  s_.ok = m.ok;
  s_.latency_ns = m.latency_ns;
  return write(s_);
}

Expected<bool> ValidationResultCodec::decode(const Idl& s, Msg& out) {
  fromHeader(s.header, out.header);
  out.request_id = s.request_id;
  out.query_id = s.query_id;
  out.primary_present = s.primary_present;
  out.constraint_holds = s.constraint_holds;
  out.reason = getStr(s.reason);
  out.ok = s.ok;
  out.latency_ns = s.latency_ns;
  return true;
}

}  // namespace divnav::bridge
