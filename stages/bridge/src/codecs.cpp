#include "divnav/bridge/codecs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>

namespace divnav::bridge {

namespace {

/// The bits of an enum field of a received sample, read without loading the enum type: a sample
/// from the wire may hold any 32-bit value, and loading one outside the enumerators' range as the
/// (C) enum type is undefined behaviour (UBSan: "not a valid value for type").
template <typename E>
std::uint32_t enumBits(const E& field) noexcept {
  static_assert(std::is_enum_v<E> && sizeof(E) == sizeof(std::uint32_t));
  std::uint32_t raw = 0;
  std::memcpy(&raw, &field, sizeof raw);
  return raw;
}

using namespace dataflow;

Status err(ErrorCode code, const std::string& what) { return Status(code, what); }
Status sizeErr(const std::string& what) { return err(ErrorCode::kSizeMismatch, what); }

/// Read-only view of an idlc sequence.
template <typename Seq>
auto seqView(const Seq& seq) noexcept {
  using Element = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<const Element>(seq._buffer, seq._buffer == nullptr ? 0 : seq._length);
}

/// Points a sample's sequence at caller memory (no copy; Cyclone only reads it on write and never
/// frees it: _release = false).
template <typename Seq, typename Element>
void lendSeq(Seq& seq, const Element* data, std::size_t count) noexcept {
  using Target = std::remove_pointer_t<decltype(seq._buffer)>;
  static_assert(sizeof(Target) == sizeof(Element));
  seq._buffer = reinterpret_cast<Target*>(const_cast<Element*>(data));
  seq._length = static_cast<std::uint32_t>(count);
  seq._maximum = static_cast<std::uint32_t>(count);
  seq._release = false;
}

template <typename Seq, typename V>
void lendVec(Seq& seq, const std::vector<V>& v) noexcept {
  lendSeq(seq, v.data(), v.size());
}

template <std::size_t N>
Status putStr(char (&dst)[N], const std::string& src, const char* field) {
  if (src.size() >= N) {
    return err(ErrorCode::kOutOfRange, std::string(field) + ": " + std::to_string(src.size()) +
                                           " characters, the IDL bound is " +
                                           std::to_string(N - 1));
  }
  std::memcpy(dst, src.data(), src.size());
  dst[src.size()] = '\0';
  return Status::ok();
}

template <std::size_t N>
std::string getStr(const char (&src)[N]) {
  return std::string(src, strnlen(src, N));
}

template <typename T>
Status finite(std::span<const T> v, const char* field) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return err(ErrorCode::kNonFinite,
                 std::string(field) + "[" + std::to_string(i) + "] is " + std::to_string(v[i]));
    }
  }
  return Status::ok();
}

Status finiteScalar(double v, const char* field) {
  if (!std::isfinite(v)) return err(ErrorCode::kNonFinite, std::string(field) + " is not finite");
  return Status::ok();
}

/// Grid of rows x cols cells, within the IDL bound, cell size finite and positive.
Status checkGrid(const divnav_msg_GridInfo& g, bool need_cell_size) {
  if (g.rows == 0 || g.cols == 0) return sizeErr("grid: zero rows or cols");
  if (static_cast<std::uint64_t>(g.rows) * g.cols > divnav_msg_kMaxMapCells) {
    return err(ErrorCode::kOutOfRange, "grid: " + std::to_string(g.rows) + " x " +
                                           std::to_string(g.cols) + " cells exceed the bound");
  }
  if (need_cell_size && !(std::isfinite(g.cell_size_m) && g.cell_size_m > 0.0)) {
    return err(ErrorCode::kNonFinite, "grid: cell_size_m must be finite and > 0");
  }
  return Status::ok();
}

template <typename W>
void toWindow(const CellWindow& w, W& out) {
  out.row_begin = static_cast<std::uint32_t>(w.y_begin);
  out.col_begin = static_cast<std::uint32_t>(w.x_begin);
  out.rows = static_cast<std::uint32_t>(w.size_y);
  out.cols = static_cast<std::uint32_t>(w.size_x);
}

Status fromWindow(const divnav_msg_CellWindow& w, const divnav_msg_GridInfo& g, CellWindow& out) {
  if (static_cast<std::uint64_t>(w.row_begin) + w.rows > g.rows ||
      static_cast<std::uint64_t>(w.col_begin) + w.cols > g.cols) {
    return err(ErrorCode::kOutOfRange, "window outside the grid");
  }
  out = CellWindow{static_cast<int>(w.col_begin), static_cast<int>(w.row_begin),
                   static_cast<int>(w.cols), static_cast<int>(w.rows)};
  return Status::ok();
}

}  // namespace

void toHeader(const MsgHeader& in, divnav_msg_Header& out) noexcept {
  out.source_stamp_ns = in.source_stamp_ns;
  out.source_seq = in.source_seq;
  out.seq = in.seq;
  out.publish_ns = in.publish_ns;
  out.query_epoch = in.query_epoch;
  out.search_epoch = in.search_epoch;
}

void fromHeader(const divnav_msg_Header& in, MsgHeader& out) noexcept {
  out.source_stamp_ns = in.source_stamp_ns;
  out.source_seq = in.source_seq;
  out.seq = in.seq;  // overwritten by the local publish
  out.publish_ns = in.publish_ns;
  out.query_epoch = in.query_epoch;
  out.search_epoch = in.search_epoch;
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
    lendVec(o.attributes, sc.attributes[i]);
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
  lendVec(out.targets, sc.targets);
  lendVec(out.query_set, sc.query_set);
  lendVec(out.dropped, sc.dropped);
  return Status::ok();
}

Status fromDecomposition(const divnav_msg_Decomposition& in, Decomposition& out) {
  out.instruction = getStr(in.instruction);
  out.primary = getStr(in.primary);
  out.source = getStr(in.source);
  const auto targets = seqView(in.targets);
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
    const auto attrs = seqView(t.attributes);
    o.attributes.resize(attrs.size());
    for (std::size_t a = 0; a < attrs.size(); ++a) o.attributes[a] = getStr(attrs[a]);
  }
  const auto qs = seqView(in.query_set);
  out.query_set.resize(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) out.query_set[i] = getStr(qs[i]);
  const auto dropped = seqView(in.dropped);
  out.dropped.resize(dropped.size());
  for (std::size_t i = 0; i < dropped.size(); ++i) {
    out.dropped[i].text = getStr(dropped[i].text);
    out.dropped[i].reason = getStr(dropped[i].reason);
  }
  return Status::ok();
}

// ---- observation ------------------------------------------------------------------------------

Status ObservationCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  if (Status s = putStr(s_.frame_id, m.frame_id, "observation.frame_id"); !s) return s;
  s_.width_px = static_cast<std::uint32_t>(std::max(0, m.width_px));
  s_.height_px = static_cast<std::uint32_t>(std::max(0, m.height_px));
  lendVec(s_.rgb, m.rgb);
  lendVec(s_.depth_m, m.depth_m);
  lendVec(s_.labels, m.labels);
  s_.fx_px = m.intrinsics.fx_px;
  s_.fy_px = m.intrinsics.fy_px;
  s_.cx_px = m.intrinsics.cx_px;
  s_.cy_px = m.intrinsics.cy_px;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s_.T_W_C[r * 4 + c] = m.T_W_C(r, c);
  }
  return write(s_);
}

Expected<bool> ObservationCodec::decode(const Idl& s, Msg& out) {
  const std::uint64_t n = static_cast<std::uint64_t>(s.width_px) * s.height_px;
  if (s.width_px == 0 || s.height_px == 0 || n > divnav_msg_kMaxImagePixels) {
    return sizeErr("observation: image " + std::to_string(s.width_px) + " x " +
                   std::to_string(s.height_px) + " is empty or over the bound");
  }
  if (s.depth_m._length != n) {
    return sizeErr("observation: depth has " + std::to_string(s.depth_m._length) + " values for " +
                   std::to_string(n) + " pixels");
  }
  if (s.rgb._length != 0 && s.rgb._length != 3 * n) {
    return sizeErr("observation: rgb has " + std::to_string(s.rgb._length) + " bytes");
  }
  if (s.labels._length != 0 && s.labels._length != n) {
    return sizeErr("observation: labels have " + std::to_string(s.labels._length) + " pixels");
  }
  if (Status st = finite(std::span<const double>(s.T_W_C, 16), "observation.T_W_C"); !st) return st;
  fromHeader(s.header, out.header);
  out.frame_id = getStr(s.frame_id);
  out.width_px = static_cast<int>(s.width_px);
  out.height_px = static_cast<int>(s.height_px);
  const auto rgb = seqView(s.rgb);
  out.rgb.assign(rgb.begin(), rgb.end());
  const auto depth = seqView(s.depth_m);
  out.depth_m.assign(depth.begin(), depth.end());  // NaN / 0 depth = no reading (allowed)
  const auto labels = seqView(s.labels);
  out.labels.assign(labels.begin(), labels.end());
  out.intrinsics.fx_px = s.fx_px;
  out.intrinsics.fy_px = s.fy_px;
  out.intrinsics.cx_px = s.cx_px;
  out.intrinsics.cy_px = s.cy_px;
  out.intrinsics.width_px = out.width_px;
  out.intrinsics.height_px = out.height_px;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.T_W_C(r, c) = s.T_W_C[r * 4 + c];
  }
  if (Status st = out.validate(); !st) return st;  // intrinsics, rigid pose
  return true;
}

// ---- patch embeddings -------------------------------------------------------------------------

Status PatchEmbeddingsCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.grid_rows = static_cast<std::uint32_t>(std::max(0, m.rows));
  s_.grid_cols = static_cast<std::uint32_t>(std::max(0, m.cols));
  s_.dim = static_cast<std::uint32_t>(std::max(0, m.dim));
  lendVec(s_.data, m.data);
  return write(s_);
}

Expected<bool> PatchEmbeddingsCodec::decode(const Idl& s, Msg& out) {
  if (s.dim == 0 || s.dim > divnav_msg_kMaxFeatureDim || s.grid_rows == 0 || s.grid_cols == 0 ||
      static_cast<std::uint64_t>(s.grid_rows) * s.grid_cols * s.dim != s.data._length) {
    return sizeErr("patch embeddings: " + std::to_string(s.grid_rows) + " x " +
                   std::to_string(s.grid_cols) + " x " + std::to_string(s.dim) + " but " +
                   std::to_string(s.data._length) + " values");
  }
  fromHeader(s.header, out.header);
  out.rows = static_cast<int>(s.grid_rows);
  out.cols = static_cast<int>(s.grid_cols);
  out.dim = static_cast<int>(s.dim);
  const auto d = seqView(s.data);
  out.data.assign(d.begin(), d.end());
  if (Status st = out.validate(); !st) return st;  // finite values
  return true;
}

// ---- cell measurements ------------------------------------------------------------------------

Status CellMeasurementsCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  const CellMeasurements& c = m.cells;
  const std::size_t n = c.size();
  const std::size_t dim = static_cast<std::size_t>(std::max(0, c.feature_dim));
  if (c.precision.size() != n || c.obstacle.size() != n || c.obstacle_weight.size() != n ||
      c.features.size() != n * dim) {
    return sizeErr("cell measurements: arrays disagree in size");
  }
  toHeader(m.header, s_.header);
  s_.grid.rows = static_cast<std::uint32_t>(std::max(0, m.grid_size_y));
  s_.grid.cols = static_cast<std::uint32_t>(std::max(0, m.grid_size_x));
  s_.grid.cell_size_m = m.cell_size_m;
  s_.grid.origin_x_m = 0.0f;
  s_.grid.origin_y_m = 0.0f;
  s_.feature_dim = static_cast<std::uint32_t>(dim);
  s_.robot_position_W[0] = c.camera_x_m;
  s_.robot_position_W[1] = c.camera_y_m;
  const std::size_t chunks = n == 0 ? 1 : (n + chunk_cells_ - 1) / chunk_cells_;
  s_.chunk_count = static_cast<std::uint32_t>(chunks);
  for (std::size_t k = 0; k < chunks; ++k) {
    const std::size_t b = k * chunk_cells_;
    const std::size_t e = std::min(n, b + chunk_cells_);
    s_.chunk_index = static_cast<std::uint32_t>(k);
    lendSeq(s_.cell_index, c.cell_index.data() + b, e - b);
    lendSeq(s_.c_new, c.precision.data() + b, e - b);
    lendSeq(s_.o_new, c.obstacle.data() + b, e - b);
    lendSeq(s_.obstacle_weight, c.obstacle_weight.data() + b, e - b);
    lendSeq(s_.features, c.features.data() + b * dim, (e - b) * dim);
    if (Status st = write(s_); !st) return st;
  }
  return Status::ok();
}

Expected<bool> CellMeasurementsCodec::decode(const Idl& s, Msg& out) {
  if (Status st = checkGrid(s.grid, true); !st) return st;
  if (s.feature_dim == 0 || s.feature_dim > divnav_msg_kMaxFeatureDim) {
    return sizeErr("cell measurements: feature_dim " + std::to_string(s.feature_dim));
  }
  if (s.chunk_count == 0 || s.chunk_index >= s.chunk_count ||
      s.chunk_count > divnav_msg_kMaxMapCells / divnav_msg_kMaxChunkCells + 1) {
    return err(ErrorCode::kOutOfRange, "cell measurements: chunk " + std::to_string(s.chunk_index) +
                                           " of " + std::to_string(s.chunk_count));
  }
  const std::uint32_t n = s.cell_index._length;
  if (s.c_new._length != n || s.o_new._length != n || s.obstacle_weight._length != n ||
      static_cast<std::uint64_t>(n) * s.feature_dim != s.features._length) {
    return sizeErr("cell measurements: per-cell arrays disagree in size");
  }
  const std::uint64_t cells = static_cast<std::uint64_t>(s.grid.rows) * s.grid.cols;
  for (std::uint32_t idx : seqView(s.cell_index)) {
    if (idx >= cells) {
      return err(ErrorCode::kOutOfRange,
                 "cell measurements: cell index " + std::to_string(idx) + " outside the grid");
    }
  }
  for (Status st : {finite(seqView(s.c_new), "c_new"), finite(seqView(s.o_new), "o_new"),
                    finite(seqView(s.obstacle_weight), "obstacle_weight"),
                    finite(seqView(s.features), "features"),
                    finite(std::span<const double>(s.robot_position_W, 2), "robot_position_W")}) {
    if (!st) return st;
  }
  for (float v : seqView(s.c_new)) {
    if (v < 0.0f) return err(ErrorCode::kOutOfRange, "cell measurements: negative c_new");
  }
  for (float v : seqView(s.obstacle_weight)) {
    if (v < 0.0f) return err(ErrorCode::kOutOfRange, "cell measurements: negative weight");
  }
  // Reassembly: chunk 0 starts a frame; later chunks must follow in order from the same frame.
  if (s.chunk_index == 0) {
    if (assembling_) ++incomplete_;
    assembling_ = true;
    next_chunk_ = 0;
    chunk_count_ = s.chunk_count;
    frame_seq_ = s.header.seq;
    frame_source_seq_ = s.header.source_seq;
    fromHeader(s.header, out.header);
    out.grid_size_x = static_cast<int>(s.grid.cols);
    out.grid_size_y = static_cast<int>(s.grid.rows);
    out.cell_size_m = s.grid.cell_size_m;
    out.cells.clear();
    out.cells.feature_dim = static_cast<int>(s.feature_dim);
    out.cells.camera_x_m = s.robot_position_W[0];
    out.cells.camera_y_m = s.robot_position_W[1];
  } else if (!assembling_ || s.chunk_index != next_chunk_ || s.chunk_count != chunk_count_ ||
             s.header.seq != frame_seq_ || s.header.source_seq != frame_source_seq_ ||
             static_cast<int>(s.feature_dim) != out.cells.feature_dim ||
             static_cast<int>(s.grid.cols) != out.grid_size_x ||
             static_cast<int>(s.grid.rows) != out.grid_size_y) {
    if (assembling_) ++incomplete_;
    assembling_ = false;
    return err(ErrorCode::kInvalidArgument,
               "cell measurements: chunk " + std::to_string(s.chunk_index) + " of frame " +
                   std::to_string(s.header.source_seq) + " out of order (frame dropped)");
  }
  const auto idx = seqView(s.cell_index);
  for (std::uint32_t i : idx) out.cells.cell_index.push_back(static_cast<std::int32_t>(i));
  const auto c = seqView(s.c_new);
  out.cells.precision.insert(out.cells.precision.end(), c.begin(), c.end());
  const auto o = seqView(s.o_new);
  out.cells.obstacle.insert(out.cells.obstacle.end(), o.begin(), o.end());
  const auto w = seqView(s.obstacle_weight);
  out.cells.obstacle_weight.insert(out.cells.obstacle_weight.end(), w.begin(), w.end());
  const auto f = seqView(s.features);
  out.cells.features.insert(out.cells.features.end(), f.begin(), f.end());
  next_chunk_ = s.chunk_index + 1;
  if (next_chunk_ < chunk_count_) return false;
  assembling_ = false;
  return true;
}

// ---- map tiles --------------------------------------------------------------------------------

Status MapTileCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  s_.tile_index = m.isBatchMarker() ? divnav_msg_kBatchMarkerTile
                                    : static_cast<std::uint32_t>(std::max(0, m.tile_index));
  s_.batch_id = m.batch_id;
  s_.batch_size = static_cast<std::uint32_t>(std::max(0, m.batch_size));
  s_.tile_row = static_cast<std::uint32_t>(std::max(0, m.tile.tile_y));
  s_.tile_col = static_cast<std::uint32_t>(std::max(0, m.tile.tile_x));
  s_.grid.rows = static_cast<std::uint32_t>(std::max(0, m.grid_size_y));
  s_.grid.cols = static_cast<std::uint32_t>(std::max(0, m.grid_size_x));
  s_.grid.cell_size_m = m.cell_size_m;
  s_.version = m.tile.version;
  s_.map_epoch = m.map_epoch;
  toHeader(m.header, s_.header);
  s_.feature_dim = static_cast<std::uint32_t>(std::max(0, m.feature_dim));
  lendVec(s_.precision, m.tile.precision);
  lendVec(s_.checked_precision, m.tile.checked_precision);
  lendVec(s_.obstacle, m.tile.obstacle);
  s_.feature_encoding =
      m.tile.features_f16.empty() ? divnav_msg_FEATURE_F32 : divnav_msg_FEATURE_F16;
  lendVec(s_.features_f32, m.tile.features_f32);
  lendVec(s_.features_f16, m.tile.features_f16);
  return write(s_);
}

Expected<bool> MapTileCodec::decode(const Idl& s, Msg& out) {
  if (Status st = checkGrid(s.grid, true); !st) return st;
  if (s.batch_size > divnav_msg_kMaxTiles) {
    return sizeErr("map tile: batch_size " + std::to_string(s.batch_size));
  }
  if (s.tile_index == divnav_msg_kBatchMarkerTile) {  // an empty batch: no tile data at all
    if (s.batch_size != 0 || s.precision._length != 0 || s.checked_precision._length != 0 ||
        s.obstacle._length != 0 || s.features_f32._length != 0 || s.features_f16._length != 0) {
      return sizeErr("map tile: a batch marker carries tile data or a batch size");
    }
    fromHeader(s.header, out.header);
    out.tile_index = Msg::kBatchMarker;
    out.grid_size_x = static_cast<int>(s.grid.cols);
    out.grid_size_y = static_cast<int>(s.grid.rows);
    out.cell_size_m = s.grid.cell_size_m;
    out.feature_dim = static_cast<int>(s.feature_dim);
    out.map_epoch = s.map_epoch;
    out.batch_id = s.batch_id;
    out.batch_size = 0;
    out.tile.precision.clear();
    out.tile.checked_precision.clear();
    out.tile.obstacle.clear();
    out.tile.cell_version.clear();
    out.tile.features_f32.clear();
    out.tile.features_f16.clear();
    return true;
  }
  if (s.batch_size == 0 && s.batch_id != 0) return sizeErr("map tile: batch of size 0");
  if (s.feature_dim == 0 || s.feature_dim > divnav_msg_kMaxFeatureDim) {
    return sizeErr("map tile: feature_dim " + std::to_string(s.feature_dim));
  }
  const std::uint32_t n = s.precision._length;
  if (n == 0 || s.checked_precision._length != n || s.obstacle._length != n) {
    return sizeErr("map tile: layer sizes disagree");
  }
  const std::uint64_t nf = static_cast<std::uint64_t>(n) * s.feature_dim;
  const bool half = enumBits(s.feature_encoding) == divnav_msg_FEATURE_F16;
  if (enumBits(s.feature_encoding) != divnav_msg_FEATURE_F32 && !half) {
    return err(ErrorCode::kOutOfRange, "map tile: unknown feature encoding");
  }
  if (half ? (s.features_f16._length != nf || s.features_f32._length != 0)
           : (s.features_f32._length != nf || s.features_f16._length != 0)) {
    return sizeErr("map tile: feature array does not match tile cells x dim");
  }
  for (Status st :
       {finite(seqView(s.precision), "precision"),
        finite(seqView(s.checked_precision), "checked_precision"),
        finite(seqView(s.obstacle), "obstacle"), finite(seqView(s.features_f32), "features_f32")}) {
    if (!st) return st;
  }
  fromHeader(s.header, out.header);
  out.tile_index = static_cast<int>(s.tile_index);
  out.grid_size_x = static_cast<int>(s.grid.cols);
  out.grid_size_y = static_cast<int>(s.grid.rows);
  out.cell_size_m = s.grid.cell_size_m;
  out.feature_dim = static_cast<int>(s.feature_dim);
  out.map_epoch = s.map_epoch;
  out.batch_id = s.batch_id;
  out.batch_size = static_cast<int>(s.batch_size);
  out.tile.tile_x = static_cast<int>(s.tile_col);
  out.tile.tile_y = static_cast<int>(s.tile_row);
  out.tile.version = s.version;
  const auto p = seqView(s.precision);
  out.tile.precision.assign(p.begin(), p.end());
  const auto cp = seqView(s.checked_precision);
  out.tile.checked_precision.assign(cp.begin(), cp.end());
  const auto o = seqView(s.obstacle);
  out.tile.obstacle.assign(o.begin(), o.end());
  out.tile.cell_version.assign(n, s.version);
  const auto f32 = seqView(s.features_f32);
  out.tile.features_f32.assign(f32.begin(), f32.end());
  const auto f16 = seqView(s.features_f16);
  out.tile.features_f16.assign(f16.begin(), f16.end());
  return true;
}

// ---- exploration layers -----------------------------------------------------------------------

Status LayersCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.grid.rows = static_cast<std::uint32_t>(std::max(0, m.layers.size_y));
  s_.grid.cols = static_cast<std::uint32_t>(std::max(0, m.layers.size_x));
  s_.grid.cell_size_m = m.cell_size_m;
  s_.map_epoch = m.map_epoch;
  s_.query_id = m.query_id;
  s_.packing = divnav_msg_PACK_BYTES;
  lendVec(s_.observed, m.layers.observed);
  lendVec(s_.explored, m.layers.explored);
  lendVec(s_.searched, m.layers.checked);
  lendVec(s_.navigable, m.layers.navigable);
  lendVec(s_.occupied, m.layers.occupied);
  return write(s_);
}

Expected<bool> LayersCodec::decode(const Idl& s, Msg& out) {
  if (Status st = checkGrid(s.grid, true); !st) return st;
  if (enumBits(s.packing) != divnav_msg_PACK_BYTES) {
    return err(ErrorCode::kInvalidArgument, "exploration layers: only PACK_BYTES is supported");
  }
  const std::uint64_t n = static_cast<std::uint64_t>(s.grid.rows) * s.grid.cols;
  const dds_sequence_octet* seqs[] = {&s.observed, &s.explored, &s.searched, &s.navigable,
                                      &s.occupied};
  for (const dds_sequence_octet* q : seqs) {
    if (q->_length != n) return sizeErr("exploration layers: a layer is not rows x cols bytes");
    for (std::uint8_t v : seqView(*q)) {
      if (v > 1) return err(ErrorCode::kOutOfRange, "exploration layers: value not 0/1");
    }
  }
  fromHeader(s.header, out.header);
  out.cell_size_m = s.grid.cell_size_m;
  out.map_epoch = s.map_epoch;
  out.query_id = s.query_id;
  out.layers.size_x = static_cast<int>(s.grid.cols);
  out.layers.size_y = static_cast<int>(s.grid.rows);
  auto copy = [](const dds_sequence_octet& q, std::vector<std::uint8_t>& v) {
    const auto b = seqView(q);
    v.assign(b.begin(), b.end());
  };
  copy(s.observed, out.layers.observed);
  copy(s.explored, out.layers.explored);
  copy(s.searched, out.layers.checked);
  copy(s.navigable, out.layers.navigable);
  copy(s.occupied, out.layers.occupied);
  return true;
}

// ---- query set --------------------------------------------------------------------------------

Status QuerySetCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.texts.size() > divnav_msg_kMaxQueries) {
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
  lendVec(s_.texts, texts_);
  lendVec(s_.kinds, kinds_);
  lendVec(s_.relations, relations_);
  s_.embedding_dim = static_cast<std::uint32_t>(std::max(0, m.embedding_dim));
  lendVec(s_.embeddings, m.embeddings);
  if (Status s = toDecomposition(m.decomposition, decomposition_, s_.decomposition); !s) return s;
  return write(s_);
}

Expected<bool> QuerySetCodec::decode(const Idl& s, Msg& out) {
  if (s.embedding_dim == 0 || s.embedding_dim > divnav_msg_kMaxFeatureDim ||
      static_cast<std::uint64_t>(s.texts._length) * s.embedding_dim != s.embeddings._length) {
    return sizeErr("query set: embeddings are not texts x embedding_dim");
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.instruction = getStr(s.instruction);
  const auto texts = seqView(s.texts);
  out.texts.resize(texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) out.texts[i] = getStr(texts[i]);
  out.embedding_dim = static_cast<int>(s.embedding_dim);
  const auto e = seqView(s.embeddings);
  out.embeddings.assign(e.begin(), e.end());
  if (Status st = fromDecomposition(s.decomposition, out.decomposition); !st) return st;
  if (Status st = out.validate(); !st) return st;  // 1..16 texts, finite unit-norm embeddings
  return true;
}

// ---- map windows ------------------------------------------------------------------------------

Status SimilarityCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  s_.map_epoch = m.map_epoch;
  s_.grid.rows = static_cast<std::uint32_t>(std::max(0, m.grid_size_y));
  s_.grid.cols = static_cast<std::uint32_t>(std::max(0, m.grid_size_x));
  s_.grid.cell_size_m = 0.0;
  toWindow(m.window, s_.window);
  s_.query_count = static_cast<std::uint32_t>(std::max(0, m.layers));
  lendVec(s_.values, m.values);
  s_.alpha = m.alpha;
  s_.full = m.full;
  return write(s_);
}

Expected<bool> SimilarityCodec::decode(const Idl& s, Msg& out) {
  if (Status st = checkGrid(s.grid, false); !st) return st;
  if (s.query_count == 0 || s.query_count > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "similarity maps: query_count out of range");
  }
  if (!std::isfinite(s.alpha)) return err(ErrorCode::kNonFinite, "similarity maps: alpha");
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.map_epoch = s.map_epoch;
  out.grid_size_x = static_cast<int>(s.grid.cols);
  out.grid_size_y = static_cast<int>(s.grid.rows);
  if (Status st = fromWindow(s.window, s.grid, out.window); !st) return st;
  out.layers = static_cast<int>(s.query_count);
  out.alpha = s.alpha;
  out.full = s.full;
  const auto v = seqView(s.values);
  out.values.assign(v.begin(), v.end());
  if (Status st = out.validate(); !st) return st;  // values sized, finite
  return true;
}

Status CombinedCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.layers != 1) return sizeErr("combined map: must have exactly one layer");
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  s_.map_epoch = m.map_epoch;
  s_.grid.rows = static_cast<std::uint32_t>(std::max(0, m.grid_size_y));
  s_.grid.cols = static_cast<std::uint32_t>(std::max(0, m.grid_size_x));
  s_.grid.cell_size_m = 0.0;
  toWindow(m.window, s_.window);
  s_.alpha = m.alpha;
  lendVec(s_.values, m.values);
  s_.full = m.full;
  return write(s_);
}

Expected<bool> CombinedCodec::decode(const Idl& s, Msg& out) {
  if (Status st = checkGrid(s.grid, false); !st) return st;
  if (!std::isfinite(s.alpha)) return err(ErrorCode::kNonFinite, "combined map: alpha");
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.map_epoch = s.map_epoch;
  out.grid_size_x = static_cast<int>(s.grid.cols);
  out.grid_size_y = static_cast<int>(s.grid.rows);
  if (Status st = fromWindow(s.window, s.grid, out.window); !st) return st;
  out.layers = 1;
  out.alpha = s.alpha;
  out.full = s.full;
  const auto v = seqView(s.values);
  out.values.assign(v.begin(), v.end());
  if (Status st = out.validate(); !st) return st;
  return true;
}

// ---- candidates -------------------------------------------------------------------------------

Status CandidatesCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  items_.resize(m.items.size());
  for (std::size_t i = 0; i < m.items.size(); ++i) {
    const nav::NavCandidate& c = m.items[i];
    divnav_msg_Candidate& o = items_[i];
    o.kind = c.source == nav::CandidateSource::kCluster ? divnav_msg_CANDIDATE_CLUSTER
                                                        : divnav_msg_CANDIDATE_FRONTIER;
    o.x_W_m = c.x_m;
    o.y_W_m = c.y_m;
    o.row = static_cast<std::uint32_t>(std::max(0, c.cell.iy));
    o.col = static_cast<std::uint32_t>(std::max(0, c.cell.ix));
    o.score = c.score;
    o.size_cells = static_cast<std::uint32_t>(std::max(0, c.size_cells));
  }
  lendVec(s_.items, items_);
  s_.chosen_index = m.chosen_index;
  return write(s_);
}

Expected<bool> CandidatesCodec::decode(const Idl& s, Msg& out) {
  const auto items = seqView(s.items);
  if (s.chosen_index < -1 || s.chosen_index >= static_cast<std::int32_t>(items.size())) {
    return err(ErrorCode::kOutOfRange, "candidates: chosen_index outside the items");
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.chosen_index = s.chosen_index;
  out.items.resize(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const divnav_msg_Candidate& c = items[i];
    if (enumBits(c.kind) > divnav_msg_CANDIDATE_CLUSTER) {
      return err(ErrorCode::kOutOfRange, "candidates: unknown kind");
    }
    if (!std::isfinite(c.x_W_m) || !std::isfinite(c.y_W_m) || !std::isfinite(c.score)) {
      return err(ErrorCode::kNonFinite, "candidates: non-finite position or score");
    }
    nav::NavCandidate& o = out.items[i];
    o.source = enumBits(c.kind) == divnav_msg_CANDIDATE_CLUSTER ? nav::CandidateSource::kCluster
                                                                : nav::CandidateSource::kFrontier;
    o.x_m = c.x_W_m;
    o.y_m = c.y_W_m;
    o.cell = CellIndex{static_cast<int>(c.col), static_cast<int>(c.row)};
    o.score = c.score;
    o.size_cells = static_cast<int>(c.size_cells);
  }
  return true;
}

// ---- action -----------------------------------------------------------------------------------

Status ActionCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.action_id = m.action_id;
  s_.kind = static_cast<divnav_msg_ActionKind>(static_cast<int>(m.kind));
  s_.linear_mps = m.linear_mps;
  s_.angular_radps = m.angular_radps;
  s_.duration_s = m.duration_s;
  return write(s_);
}

Expected<bool> ActionCodec::decode(const Idl& s, Msg& out) {
  if (enumBits(s.kind) > divnav_msg_ACTION_VELOCITY)
    return err(ErrorCode::kOutOfRange, "action: kind");
  for (Status st : {finiteScalar(s.linear_mps, "action.linear_mps"),
                    finiteScalar(s.angular_radps, "action.angular_radps"),
                    finiteScalar(s.duration_s, "action.duration_s")}) {
    if (!st) return st;
  }
  if (s.duration_s < 0.0) return err(ErrorCode::kOutOfRange, "action: negative duration");
  fromHeader(s.header, out.header);
  out.action_id = s.action_id;
  out.kind = static_cast<ActionKind>(enumBits(s.kind));
  out.linear_mps = s.linear_mps;
  out.angular_radps = s.angular_radps;
  out.duration_s = s.duration_s;
  return true;
}

// ---- detections -------------------------------------------------------------------------------

Status DetectionsCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  items_.resize(m.items.size());
  for (std::size_t i = 0; i < m.items.size(); ++i) {
    const DetectionItem& d = m.items[i];
    divnav_msg_Detection& o = items_[i];
    if (Status s = putStr(o.label, d.detection.label, "detection.label"); !s) return s;
    o.score = d.detection.score;
    o.box = divnav_msg_PixelBox{d.detection.box.x_min_px, d.detection.box.y_min_px,
                                d.detection.box.x_max_px, d.detection.box.y_max_px};
    o.instance_id = d.detection.instance_id;
    o.has_position = d.has_position;
    for (int k = 0; k < 3; ++k) o.position_W[k] = d.position_W[k];
  }
  lendVec(s_.items, items_);
  return write(s_);
}

Expected<bool> DetectionsCodec::decode(const Idl& s, Msg& out) {
  const auto items = seqView(s.items);
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.items.resize(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const divnav_msg_Detection& d = items[i];
    if (!std::isfinite(d.score) || d.score < 0.0f || d.score > 1.0f) {
      return err(ErrorCode::kOutOfRange, "detection: score outside [0, 1]");
    }
    if (d.box.x_max_px < d.box.x_min_px || d.box.y_max_px < d.box.y_min_px) {
      return err(ErrorCode::kOutOfRange, "detection: inverted box");
    }
    if (Status st = finite(std::span<const double>(d.position_W, 3), "detection.position_W"); !st) {
      return st;
    }
    DetectionItem& o = out.items[i];
    o.detection.label = getStr(d.label);
    o.detection.score = d.score;
    o.detection.box = PixelBox{d.box.x_min_px, d.box.y_min_px, d.box.x_max_px, d.box.y_max_px};
    o.detection.instance_id = d.instance_id;
    o.has_position = d.has_position;
    for (int k = 0; k < 3; ++k) o.position_W[k] = d.position_W[k];
  }
  return true;
}

// ---- instruction ------------------------------------------------------------------------------

Status InstructionCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  if (Status s = putStr(s_.text, m.text, "instruction.text"); !s) return s;
  s_.scope = static_cast<divnav_msg_QueryScope>(static_cast<int>(m.scope));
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
  lendVec(s_.rgb, m.rgb);
  lendVec(s_.labels, m.labels);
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
  const auto rgb = seqView(s.rgb);
  out.rgb.assign(rgb.begin(), rgb.end());
  const auto labels = seqView(s.labels);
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

// ---- mission ----------------------------------------------------------------------------------

// The IDL enums list the C++ enumerators in their order (the codecs cast between them).
static_assert(divnav_msg_PLAN_OK == static_cast<int>(nav::PlanError::kNone) &&
              divnav_msg_PLAN_NO_PATH == static_cast<int>(nav::PlanError::kNoPath) &&
              divnav_msg_PLAN_TIMEOUT == static_cast<int>(nav::PlanError::kTimeout));
static_assert(divnav_msg_MISSION_IDLE == static_cast<int>(nav::MissionState::kIdle) &&
              divnav_msg_MISSION_FOUND == static_cast<int>(nav::MissionState::kFound) &&
              divnav_msg_MISSION_WAITING == static_cast<int>(nav::MissionState::kWaiting));
static_assert(divnav_msg_TERMINATION_NONE == static_cast<int>(nav::TerminationReason::kNone) &&
              divnav_msg_TERMINATION_STEP_BUDGET ==
                  static_cast<int>(nav::TerminationReason::kStepBudget) &&
              divnav_msg_TERMINATION_APPROACH_TIMEOUT ==
                  static_cast<int>(nav::TerminationReason::kApproachTimeout));

// ---- path -------------------------------------------------------------------------------------

Status PathCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.waypoints.size() > divnav_msg_kMaxPathPoints) {
    return err(ErrorCode::kOutOfRange, "path: more than kMaxPathPoints waypoints");
  }
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  s_.has_goal = m.has_goal;
  s_.goal_is_object = m.goal_is_object;
  s_.goal_W = {m.goal.x_m, m.goal.y_m};
  points_.resize(m.waypoints.size());
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    points_[i] = {m.waypoints[i].x_m, m.waypoints[i].y_m};
  }
  lendVec(s_.points, points_);
  s_.cost = m.cost;
  s_.length_m = m.length_m;
  s_.plan_error = static_cast<divnav_msg_PlanError>(m.plan_error);
  return write(s_);
}

Expected<bool> PathCodec::decode(const Idl& s, Msg& out) {
  const auto points = seqView(s.points);
  if (!std::isfinite(s.goal_W.x_W_m) || !std::isfinite(s.goal_W.y_W_m) || !std::isfinite(s.cost) ||
      !std::isfinite(s.length_m) || s.cost < 0.0 || s.length_m < 0.0) {
    return err(ErrorCode::kNonFinite, "path: non-finite or negative goal, cost or length");
  }
  if (enumBits(s.plan_error) > divnav_msg_PLAN_TIMEOUT) {
    return err(ErrorCode::kOutOfRange, "path: plan_error out of range");
  }
  for (const divnav_msg_PathPoint& p : points) {
    if (!std::isfinite(p.x_W_m) || !std::isfinite(p.y_W_m)) {
      return err(ErrorCode::kNonFinite, "path: non-finite waypoint");
    }
  }
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.has_goal = s.has_goal;
  out.goal_is_object = s.goal_is_object;
  out.goal = {s.goal_W.x_W_m, s.goal_W.y_W_m};
  out.waypoints.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    out.waypoints[i] = {points[i].x_W_m, points[i].y_W_m};
  out.cost = s.cost;
  out.length_m = s.length_m;
  out.plan_error = static_cast<nav::PlanError>(enumBits(s.plan_error));
  return true;
}

Status MissionStatusCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.query_id = m.query_id;
  s_.target_index = m.target_index;
  s_.target_count = m.target_count;
  if (Status s = putStr(s_.instruction, m.instruction, "mission.instruction"); !s) return s;
  s_.state = static_cast<divnav_msg_MissionState>(m.state);
  s_.step = m.step;
  s_.distance_to_goal_m = m.distance_to_goal_m;
  s_.found = m.found;
  s_.finished = m.finished;
  s_.checked_resets = m.checked_resets;
  s_.validations = m.validations;
  s_.rejections = m.rejections;
  s_.approach_timeouts = m.approach_timeouts;
  s_.termination = static_cast<divnav_msg_TerminationReason>(m.termination);
  return write(s_);
}

Expected<bool> MissionStatusCodec::decode(const Idl& s, Msg& out) {
  if (s.target_count < 0 || s.target_index < 0 || s.found < 0) {
    return err(ErrorCode::kOutOfRange, "mission status: negative count");
  }
  if (enumBits(s.state) > divnav_msg_MISSION_WAITING ||
      enumBits(s.termination) > divnav_msg_TERMINATION_APPROACH_TIMEOUT) {
    return err(ErrorCode::kOutOfRange, "mission status: state or termination out of range");
  }
  if (Status st = finiteScalar(s.distance_to_goal_m, "mission.distance_to_goal_m"); !st) return st;
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.target_index = s.target_index;
  out.target_count = s.target_count;
  out.instruction = getStr(s.instruction);
  out.state = static_cast<nav::MissionState>(enumBits(s.state));
  out.step = s.step;
  out.distance_to_goal_m = s.distance_to_goal_m;
  out.found = s.found;
  out.finished = s.finished;
  out.checked_resets = s.checked_resets;
  out.validations = s.validations;
  out.rejections = s.rejections;
  out.approach_timeouts = s.approach_timeouts;
  out.termination = static_cast<nav::TerminationReason>(enumBits(s.termination));
  return true;
}

Status GroundTruthCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.targets.size() > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "ground truth: more than kMaxQueries targets");
  }
  toHeader(m.header, s_.header);
  s_.episode_id = m.episode_id;
  s_.agent_x_m = m.agent_x_m;
  s_.agent_y_m = m.agent_y_m;
  s_.agent_yaw_rad = m.agent_yaw_rad;
  s_.path_length_m = m.path_length_m;
  targets_.resize(m.targets.size());
  for (std::size_t i = 0; i < m.targets.size(); ++i) {
    const GroundTruthTarget& t = m.targets[i];
    if (Status s = putStr(targets_[i].instruction, t.instruction, "gt.instruction"); !s) return s;
    if (Status s = putStr(targets_[i].kind, t.kind, "gt.kind"); !s) return s;
    targets_[i].instance_id = t.instance_id;
    for (int k = 0; k < 3; ++k) targets_[i].position_W[k] = t.position_W[k];
  }
  lendVec(s_.targets, targets_);
  return write(s_);
}

Expected<bool> GroundTruthCodec::decode(const Idl& s, Msg& out) {
  for (Status st :
       {finiteScalar(s.agent_x_m, "gt.agent_x_m"), finiteScalar(s.agent_y_m, "gt.agent_y_m"),
        finiteScalar(s.agent_yaw_rad, "gt.agent_yaw_rad"),
        finiteScalar(s.path_length_m, "gt.path_length_m")}) {
    if (!st) return st;
  }
  fromHeader(s.header, out.header);
  out.episode_id = s.episode_id;
  out.agent_x_m = s.agent_x_m;
  out.agent_y_m = s.agent_y_m;
  out.agent_yaw_rad = s.agent_yaw_rad;
  out.path_length_m = s.path_length_m;
  const auto targets = seqView(s.targets);
  out.targets.resize(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (Status st = finite(std::span<const double>(targets[i].position_W, 3), "gt.position_W");
        !st) {
      return st;
    }
    out.targets[i].instruction = getStr(targets[i].instruction);
    out.targets[i].kind = getStr(targets[i].kind);
    out.targets[i].instance_id = targets[i].instance_id;
    for (int k = 0; k < 3; ++k) out.targets[i].position_W[k] = targets[i].position_W[k];
  }
  return true;
}

}  // namespace divnav::bridge
