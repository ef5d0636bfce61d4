// Codecs of the sensor and perception topics: observation, patch embeddings, detections.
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

// ---- observation ------------------------------------------------------------------------------

Status ObservationCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  if (Status s = putStr(s_.frame_id, m.frame_id, "observation.frame_id"); !s) return s;
  s_.width_px = static_cast<std::uint32_t>(std::max(0, m.width_px));
  s_.height_px = static_cast<std::uint32_t>(std::max(0, m.height_px));
  dds::lend(s_.rgb, m.rgb);
  dds::lend(s_.depth_m, m.depth_m);
  dds::lend(s_.labels, m.labels);
  s_.fx_px = m.intrinsics.fx_px;
  s_.fy_px = m.intrinsics.fy_px;
  s_.cx_px = m.intrinsics.cx_px;
  s_.cy_px = m.intrinsics.cy_px;
  putTransform(m.T_W_C, s_.T_W_C);
  return write(s_);
}

Expected<bool> ObservationCodec::decode(const Idl& s, Msg& out) {
  // The wire bound only (so nothing larger is copied); ObservationMsg::validate() is the one
  // check of the frame itself (sizes, intrinsics, rigid pose), as for every producer.
  const std::uint64_t n = static_cast<std::uint64_t>(s.width_px) * s.height_px;
  if (s.width_px == 0 || s.height_px == 0 || n > divnav_msg_kMaxImagePixels ||
      s.depth_m._length > n || s.rgb._length > 3 * n || s.labels._length > n) {
    return sizeErr("observation: image " + std::to_string(s.width_px) + " x " +
                   std::to_string(s.height_px) +
                   " is empty or over the bound, or an array is "
                   "larger than the image");
  }
  fromHeader(s.header, out.header);
  out.frame_id = getStr(s.frame_id);
  out.width_px = static_cast<int>(s.width_px);
  out.height_px = static_cast<int>(s.height_px);
  const auto rgb = dds::view(s.rgb);
  out.rgb.assign(rgb.begin(), rgb.end());
  const auto depth = dds::view(s.depth_m);
  out.depth_m.assign(depth.begin(), depth.end());  // NaN / 0 depth = no reading (allowed)
  const auto labels = dds::view(s.labels);
  out.labels.assign(labels.begin(), labels.end());
  out.intrinsics.fx_px = s.fx_px;
  out.intrinsics.fy_px = s.fy_px;
  out.intrinsics.cx_px = s.cx_px;
  out.intrinsics.cy_px = s.cy_px;
  out.intrinsics.width_px = out.width_px;
  out.intrinsics.height_px = out.height_px;
  out.T_W_C = takeTransform(s.T_W_C);
  if (Status st = out.validate(); !st) return st;  // intrinsics, rigid pose
  return true;
}

// ---- pose -------------------------------------------------------------------------------------

Status PoseCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  putTransform(m.T_W_C, s_.T_W_C);
  return write(s_);
}

Expected<bool> PoseCodec::decode(const Idl& s, Msg& out) {
  Msg in;
  in.T_W_C = takeTransform(s.T_W_C);
  if (Status st = in.validate(); !st) return Status(st.code(), "pose: " + st.message());
  fromHeader(s.header, in.header);
  out = in;
  return true;
}

// ---- patch embeddings -------------------------------------------------------------------------

Status PatchEmbeddingsCodec::encode(const Msg& m, const SampleWriter<Idl>& write) {
  toHeader(m.header, s_.header);
  s_.grid_rows = static_cast<std::uint32_t>(std::max(0, m.rows));
  s_.grid_cols = static_cast<std::uint32_t>(std::max(0, m.cols));
  s_.dim = static_cast<std::uint32_t>(std::max(0, m.dim));
  dds::lend(s_.data, m.data);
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
  const auto d = dds::view(s.data);
  out.data.assign(d.begin(), d.end());
  if (Status st = out.validate(); !st) return st;  // finite values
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
  dds::lend(s_.items, items_);
  return write(s_);
}

Expected<bool> DetectionsCodec::decode(const Idl& s, Msg& out) {
  const auto items = dds::view(s.items);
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

}  // namespace divnav::bridge
