// Codecs of the map topics: cell measurements, map tiles, exploration layers, similarity and S_comb
// windows.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec_support.hpp"
#include "divnav/bridge/bit_packing.hpp"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/sequence.hpp"

namespace divnav::bridge {

using namespace dataflow;
using namespace detail;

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
    dds::lend(s_.cell_index, c.cell_index.data() + b, e - b);
    dds::lend(s_.c_new, c.precision.data() + b, e - b);
    dds::lend(s_.o_new, c.obstacle.data() + b, e - b);
    dds::lend(s_.obstacle_weight, c.obstacle_weight.data() + b, e - b);
    dds::lend(s_.features, c.features.data() + b * dim, (e - b) * dim);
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
  for (std::uint32_t idx : dds::view(s.cell_index)) {
    if (idx >= cells) {
      return err(ErrorCode::kOutOfRange,
                 "cell measurements: cell index " + std::to_string(idx) + " outside the grid");
    }
  }
  for (Status st : {finite(dds::view(s.c_new), "c_new"), finite(dds::view(s.o_new), "o_new"),
                    finite(dds::view(s.obstacle_weight), "obstacle_weight"),
                    finite(dds::view(s.features), "features"),
                    finite(std::span<const double>(s.robot_position_W, 2), "robot_position_W")}) {
    if (!st) return st;
  }
  for (float v : dds::view(s.c_new)) {
    if (v < 0.0f) return err(ErrorCode::kOutOfRange, "cell measurements: negative c_new");
  }
  for (float v : dds::view(s.obstacle_weight)) {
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
  const auto idx = dds::view(s.cell_index);
  for (std::uint32_t i : idx) out.cells.cell_index.push_back(static_cast<std::int32_t>(i));
  const auto c = dds::view(s.c_new);
  out.cells.precision.insert(out.cells.precision.end(), c.begin(), c.end());
  const auto o = dds::view(s.o_new);
  out.cells.obstacle.insert(out.cells.obstacle.end(), o.begin(), o.end());
  const auto w = dds::view(s.obstacle_weight);
  out.cells.obstacle_weight.insert(out.cells.obstacle_weight.end(), w.begin(), w.end());
  const auto f = dds::view(s.features);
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
  dds::lend(s_.precision, m.tile.precision);
  dds::lend(s_.checked_precision, m.tile.checked_precision);
  dds::lend(s_.obstacle, m.tile.obstacle);
  s_.feature_encoding =
      m.tile.features_f16.empty() ? divnav_msg_FEATURE_F32 : divnav_msg_FEATURE_F16;
  dds::lend(s_.features_f32, m.tile.features_f32);
  dds::lend(s_.features_f16, m.tile.features_f16);
  return write(s_);
}

namespace {

/// What a tile sample and a batch marker both carry: header, grid, feature dim, epoch, batch.
void takeTileFields(const divnav_msg_MapTile& s, MapTileMsg& out) {
  fromHeader(s.header, out.header);
  out.grid_size_x = static_cast<int>(s.grid.cols);
  out.grid_size_y = static_cast<int>(s.grid.rows);
  out.cell_size_m = s.grid.cell_size_m;
  out.feature_dim = static_cast<int>(s.feature_dim);
  out.map_epoch = s.map_epoch;
  out.batch_id = s.batch_id;
}

}  // namespace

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
    takeTileFields(s, out);
    out.tile_index = Msg::kBatchMarker;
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
  for (Status st : {finite(dds::view(s.precision), "precision"),
                    finite(dds::view(s.checked_precision), "checked_precision"),
                    finite(dds::view(s.obstacle), "obstacle"),
                    finite(dds::view(s.features_f32), "features_f32")}) {
    if (!st) return st;
  }
  takeTileFields(s, out);
  out.tile_index = static_cast<int>(s.tile_index);
  out.batch_size = static_cast<int>(s.batch_size);
  out.tile.tile_x = static_cast<int>(s.tile_col);
  out.tile.tile_y = static_cast<int>(s.tile_row);
  out.tile.version = s.version;
  const auto p = dds::view(s.precision);
  out.tile.precision.assign(p.begin(), p.end());
  const auto cp = dds::view(s.checked_precision);
  out.tile.checked_precision.assign(cp.begin(), cp.end());
  const auto o = dds::view(s.obstacle);
  out.tile.obstacle.assign(o.begin(), o.end());
  out.tile.cell_version.assign(n, s.version);
  const auto f32 = dds::view(s.features_f32);
  out.tile.features_f32.assign(f32.begin(), f32.end());
  const auto f16 = dds::view(s.features_f16);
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
  s_.packing = divnav_msg_PACK_BITS;
  const std::vector<std::uint8_t>* layers[] = {&m.layers.observed, &m.layers.explored,
                                               &m.layers.checked, &m.layers.navigable,
                                               &m.layers.occupied};
  const std::size_t n = static_cast<std::size_t>(s_.grid.rows) * s_.grid.cols;
  dds_sequence_octet* seqs[] = {&s_.observed, &s_.explored, &s_.searched, &s_.navigable,
                                &s_.occupied};
  for (int k = 0; k < 5; ++k) {
    if (layers[k]->size() != n) return sizeErr("exploration layers: a layer is not rows x cols");
    bits_[k].resize(packedBytes(n));
    if (!packBits(*layers[k], bits_[k])) {
      return err(ErrorCode::kOutOfRange, "exploration layers: value not 0/1");
    }
    dds::lend(*seqs[k], bits_[k]);
  }
  return write(s_);
}

Expected<bool> LayersCodec::decode(const Idl& s, Msg& out) {
  if (Status st = checkGrid(s.grid, true); !st) return st;
  const std::uint32_t packing = enumBits(s.packing);
  if (packing != divnav_msg_PACK_BYTES && packing != divnav_msg_PACK_BITS) {
    return err(ErrorCode::kInvalidArgument,
               "exploration layers: unknown packing " + std::to_string(packing));
  }
  const bool bits = packing == divnav_msg_PACK_BITS;
  const std::uint64_t n = static_cast<std::uint64_t>(s.grid.rows) * s.grid.cols;
  const std::uint64_t bytes = bits ? packedBytes(n) : n;
  const dds_sequence_octet* seqs[] = {&s.observed, &s.explored, &s.searched, &s.navigable,
                                      &s.occupied};
  // Every check before anything is written: a refused sample leaves `out` unchanged.
  for (const dds_sequence_octet* q : seqs) {
    if (q->_length != bytes) {
      return sizeErr(bits ? "exploration layers: a layer is not (rows x cols + 7) / 8 bytes"
                          : "exploration layers: a layer is not rows x cols bytes");
    }
    const auto b = dds::view(*q);
    if (bits) {
      if (n % 8 != 0 && (b[n / 8] >> (n % 8)) != 0) {
        return err(ErrorCode::kOutOfRange, "exploration layers: bits set past the last cell");
      }
      continue;
    }
    for (std::uint8_t v : b) {
      if (v > 1) return err(ErrorCode::kOutOfRange, "exploration layers: value not 0/1");
    }
  }
  std::vector<std::uint8_t>* targets[] = {&out.layers.observed, &out.layers.explored,
                                          &out.layers.checked, &out.layers.navigable,
                                          &out.layers.occupied};
  fromHeader(s.header, out.header);
  out.cell_size_m = s.grid.cell_size_m;
  out.map_epoch = s.map_epoch;
  out.query_id = s.query_id;
  out.layers.size_x = static_cast<int>(s.grid.cols);
  out.layers.size_y = static_cast<int>(s.grid.rows);
  for (int k = 0; k < 5; ++k) {
    const auto b = dds::view(*seqs[k]);
    if (bits) {
      targets[k]->resize(n);
      unpackBits(b, *targets[k]);
    } else {
      targets[k]->assign(b.begin(), b.end());
    }
  }
  return true;
}

// ---- map windows ------------------------------------------------------------------------------
// S_i (one layer per query) and S_comb (one layer) share the window layout.

namespace {

template <typename Sample>
void putWindow(const MapWindowMsg& m, Sample& s) {
  toHeader(m.header, s.header);
  s.query_id = m.query_id;
  s.map_epoch = m.map_epoch;
  s.grid.rows = static_cast<std::uint32_t>(std::max(0, m.grid_size_y));
  s.grid.cols = static_cast<std::uint32_t>(std::max(0, m.grid_size_x));
  s.grid.cell_size_m = 0.0;
  toWindow(m.window, s.window);
  s.alpha = m.alpha;
  s.full = m.full;
  dds::lend(s.values, m.values);
}

/// The window part of a sample into `out` (not validated yet: the caller adds the evidence).
template <typename Sample>
Status takeWindow(const Sample& s, int layers, const char* what, MapWindowMsg& out) {
  if (Status st = checkGrid(s.grid, false); !st) return st;
  if (!std::isfinite(s.alpha)) return err(ErrorCode::kNonFinite, std::string(what) + ": alpha");
  fromHeader(s.header, out.header);
  out.query_id = s.query_id;
  out.map_epoch = s.map_epoch;
  out.grid_size_x = static_cast<int>(s.grid.cols);
  out.grid_size_y = static_cast<int>(s.grid.rows);
  if (Status st = fromWindow(s.window, s.grid, out.window); !st) return st;
  out.layers = layers;
  out.alpha = s.alpha;
  out.full = s.full;
  const auto v = dds::view(s.values);
  out.values.assign(v.begin(), v.end());
  return Status::ok();
}

static_assert(divnav_msg_kMaxEvidencePeaks == SatisfactionEvidence::kMaxPeaks,
              "the wire's evidence bound is the message's");

/// The evidence of a CombinedMap sample, checked whether valid or not (a remote writer's values):
/// finite, cells inside the grid or -1, layers below 64 (MapWindowMsg::validate()).
Status takeEvidence(const divnav_msg_CombinedMap& s, SatisfactionEvidence& out) {
  const auto texts = dds::view(s.evidence_texts);
  if (texts.size() > divnav_msg_kMaxEvidencePeaks) {
    return err(ErrorCode::kOutOfRange, "combined map: more than kMaxEvidencePeaks peaks");
  }
  if (!std::isfinite(s.evidence_level) || !std::isfinite(s.evidence_peak)) {
    return err(ErrorCode::kNonFinite, "combined map: non-finite evidence level or peak");
  }
  const std::int64_t cells = static_cast<std::int64_t>(s.grid.rows) * s.grid.cols;
  auto cellOk = [cells](std::int32_t c) { return c >= -1 && c < cells; };
  if (!cellOk(s.evidence_peak_cell)) {
    return err(ErrorCode::kOutOfRange, "combined map: evidence peak cell " +
                                           std::to_string(s.evidence_peak_cell) +
                                           " outside the grid");
  }
  out.texts.resize(texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const divnav_msg_TextPeak& t = texts[i];
    if (!std::isfinite(t.value)) {
      return err(ErrorCode::kNonFinite,
                 "combined map: evidence_texts[" + std::to_string(i) + "] value is not finite");
    }
    if (!cellOk(t.cell) || t.layer >= 64) {
      return err(ErrorCode::kOutOfRange, "combined map: evidence_texts[" + std::to_string(i) +
                                             "] layer or cell outside the maps");
    }
    out.texts[i] = TextPeak{static_cast<int>(t.layer), t.value, static_cast<int>(t.cell)};
  }
  out.valid = s.evidence_valid;
  out.level = s.evidence_level;
  out.peak = s.evidence_peak;
  out.peak_cell = static_cast<int>(s.evidence_peak_cell);
  return Status::ok();
}

}  // namespace

Status SimilarityCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  putWindow(m, s_);
  s_.query_count = static_cast<std::uint32_t>(std::max(0, m.layers));
  return write(s_);
}

Expected<bool> SimilarityCodec::decode(const Idl& s, Msg& out) {
  if (s.query_count == 0 || s.query_count > divnav_msg_kMaxQueries) {
    return err(ErrorCode::kOutOfRange, "similarity maps: query_count out of range");
  }
  if (Status st = takeWindow(s, static_cast<int>(s.query_count), "similarity maps", out); !st) {
    return st;
  }
  out.evidence = SatisfactionEvidence{};           // S_comb windows alone carry it
  if (Status st = out.validate(); !st) return st;  // values sized, finite
  return true;
}

Status CombinedCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  if (m.layers != 1) return sizeErr("combined map: must have exactly one layer");
  putWindow(m, s_);
  const SatisfactionEvidence& e = m.evidence;
  evidence_texts_.clear();
  if (e.valid) {
    if (e.texts.size() > divnav_msg_kMaxEvidencePeaks) {
      return err(ErrorCode::kOutOfRange, "combined map: more than kMaxEvidencePeaks peaks");
    }
    for (const TextPeak& t : e.texts) {
      if (t.layer < 0) return err(ErrorCode::kOutOfRange, "combined map: negative evidence layer");
      evidence_texts_.push_back(
          divnav_msg_TextPeak{static_cast<std::uint32_t>(t.layer), t.value, t.cell});
    }
  }
  // Not valid: nothing computed, sent as the defaults (the receiver checks the values anyway).
  s_.evidence_valid = e.valid;
  s_.evidence_level = e.valid ? e.level : 0.0f;
  s_.evidence_peak = e.valid ? e.peak : 0.0f;
  s_.evidence_peak_cell = e.valid ? e.peak_cell : -1;
  dds::lend(s_.evidence_texts, evidence_texts_);
  return write(s_);
}

Expected<bool> CombinedCodec::decode(const Idl& s, Msg& out) {
  if (Status st = takeWindow(s, 1, "combined map", out); !st) return st;
  if (Status st = takeEvidence(s, out.evidence); !st) return st;
  if (Status st = out.validate(); !st) return st;  // values sized, finite; the evidence too
  return true;
}

}  // namespace divnav::bridge
