#include "divnav/dds/conversions.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <string>

#include "divnav/core/rigid_pose.hpp"

namespace divnav::dds {

void fillHeader(divnav_msg_Header& header, std::int64_t source_stamp_ns, std::uint64_t source_seq,
                std::uint64_t seq) {
  header.source_stamp_ns = source_stamp_ns;
  header.source_seq = source_seq;
  header.seq = seq;
  header.publish_ns = monotonicNowNs();
}

Expected<ObservationView> viewObservation(const divnav_msg_Observation& msg) {
  if (msg.width_px == 0 || msg.height_px == 0 || msg.width_px > 65535 || msg.height_px > 65535) {
    return Status(ErrorCode::kInvalidArgument, "observation size " + std::to_string(msg.width_px) +
                                                   "x" + std::to_string(msg.height_px) +
                                                   " px: both must be in 1..65535");
  }
  const std::size_t pixels = static_cast<std::size_t>(msg.width_px) * msg.height_px;
  if (msg.rgb._length != pixels * 3) {
    return Status(ErrorCode::kSizeMismatch,
                  "observation rgb has " + std::to_string(msg.rgb._length) + " bytes, " +
                      std::to_string(msg.width_px) + "x" + std::to_string(msg.height_px) +
                      " px needs " + std::to_string(pixels * 3));
  }
  if (msg.depth_m._length != pixels) {
    return Status(ErrorCode::kSizeMismatch,
                  "observation depth has " + std::to_string(msg.depth_m._length) +
                      " values, the image size needs " + std::to_string(pixels));
  }
  ObservationView out;
  out.intrinsics.fx_px = msg.fx_px;
  out.intrinsics.fy_px = msg.fy_px;
  out.intrinsics.cx_px = msg.cx_px;
  out.intrinsics.cy_px = msg.cy_px;
  out.intrinsics.width_px = static_cast<int>(msg.width_px);
  out.intrinsics.height_px = static_cast<int>(msg.height_px);
  if (Status s = out.intrinsics.validate(); !s) return s;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.T_W_C(r, c) = msg.T_W_C[r * 4 + c];
  }
  if (Status s = validateRigidTransform(out.T_W_C); !s) return s;
  out.rgb.rgb = msg.rgb._buffer;
  out.rgb.width_px = static_cast<int>(msg.width_px);
  out.rgb.height_px = static_cast<int>(msg.height_px);
  out.depth.depth_m = msg.depth_m._buffer;
  out.depth.width_px = static_cast<int>(msg.width_px);
  out.depth.height_px = static_cast<int>(msg.height_px);
  return out;
}

Status fillObservationMessage(const RgbImageView& rgb, const DepthImageView& depth,
                              const CameraIntrinsics& intrinsics, const Eigen::Matrix4d& T_W_C,
                              const char* frame_id, const divnav_msg_Header& header,
                              divnav_msg_Observation& out) {
  if (rgb.rgb == nullptr || depth.depth_m == nullptr) {
    return Status(ErrorCode::kInvalidArgument, "observation: rgb or depth buffer is null");
  }
  if (rgb.width_px != depth.width_px || rgb.height_px != depth.height_px ||
      intrinsics.width_px != depth.width_px || intrinsics.height_px != depth.height_px) {
    return Status(ErrorCode::kSizeMismatch,
                  "observation: rgb " + std::to_string(rgb.width_px) + "x" +
                      std::to_string(rgb.height_px) + ", depth " + std::to_string(depth.width_px) +
                      "x" + std::to_string(depth.height_px) + ", intrinsics " +
                      std::to_string(intrinsics.width_px) + "x" +
                      std::to_string(intrinsics.height_px) + " px must agree");
  }
  if (depth.pixelCount() > divnav_msg_kMaxImagePixels) {
    return Status(ErrorCode::kOutOfRange, "observation: " + std::to_string(depth.pixelCount()) +
                                              " pixels exceed the topic bound of " +
                                              std::to_string(divnav_msg_kMaxImagePixels));
  }
  if (Status s = intrinsics.validate(); !s) return s;
  if (Status s = validateRigidTransform(T_W_C); !s) return s;
  out.header = header;
  std::snprintf(out.frame_id, sizeof(out.frame_id), "%s", frame_id == nullptr ? "" : frame_id);
  out.width_px = static_cast<std::uint32_t>(depth.width_px);
  out.height_px = static_cast<std::uint32_t>(depth.height_px);
  // Cyclone's sequences have non-const buffers; the write path only reads them.
  lend(out.rgb, const_cast<std::uint8_t*>(rgb.rgb), rgb.pixelCount() * 3);
  lend(out.depth_m, const_cast<float*>(depth.depth_m), depth.pixelCount());
  out.fx_px = intrinsics.fx_px;
  out.fy_px = intrinsics.fy_px;
  out.cx_px = intrinsics.cx_px;
  out.cy_px = intrinsics.cy_px;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.T_W_C[r * 4 + c] = T_W_C(r, c);
  }
  return Status::ok();
}

Expected<PatchGridView> viewPatchEmbeddings(const divnav_msg_PatchEmbeddings& msg) {
  if (msg.grid_rows == 0 || msg.grid_cols == 0 || msg.dim == 0 ||
      msg.dim > divnav_msg_kMaxFeatureDim || msg.grid_rows > 4096 || msg.grid_cols > 4096) {
    return Status(ErrorCode::kInvalidArgument, "patch grid " + std::to_string(msg.grid_rows) + "x" +
                                                   std::to_string(msg.grid_cols) + "x" +
                                                   std::to_string(msg.dim) +
                                                   ": rows and cols must be positive, dim in 1.." +
                                                   std::to_string(divnav_msg_kMaxFeatureDim));
  }
  const std::size_t expected = static_cast<std::size_t>(msg.grid_rows) * msg.grid_cols * msg.dim;
  if (msg.data._length != expected) {
    return Status(ErrorCode::kSizeMismatch,
                  "patch embeddings hold " + std::to_string(msg.data._length) +
                      " floats, rows*cols*dim = " + std::to_string(expected));
  }
  PatchGridView out;
  out.data = msg.data._buffer;
  out.grid_rows = static_cast<int>(msg.grid_rows);
  out.grid_cols = static_cast<int>(msg.grid_cols);
  out.dim = static_cast<int>(msg.dim);
  if (Status s = out.validate(); !s) return s;
  return out;
}

void toHealthMessage(const runtime::StageHealthSnapshot& health, const char* stage,
                     divnav_msg_StageState state, std::int64_t stamp_ns,
                     divnav_msg_StageHealth& out) noexcept {
  std::snprintf(out.stage, sizeof(out.stage), "%s", stage == nullptr ? "" : stage);
  out.state = state;
  out.stamp_ns = stamp_ns;
  out.ticks = health.ticks;
  out.period_ns = health.period_ns;
  out.last_processing_ns = health.last_processing_ns;
  out.max_processing_ns = health.max_processing_ns;
  out.overruns = health.overruns;
  out.dropped = health.dropped;
  out.rejected = health.rejected;
  out.last_source_seq = health.last_source_seq;
  out.skipped = health.skipped;
  out.lost = health.lost;
  out.stale = health.stale;
  out.deadline_missed = health.deadline_missed;
  out.tick_p50_ns = health.tick_p50_ns;
  out.tick_p99_ns = health.tick_p99_ns;
  out.age_count = health.age_count;
  out.age_p50_ns = health.age_p50_ns;
  out.age_p99_ns = health.age_p99_ns;
}

std::uint16_t floatToHalfBits(float value) noexcept {
  const std::uint32_t f = std::bit_cast<std::uint32_t>(value);
  const std::uint32_t sign = (f >> 16) & 0x8000u;
  const std::uint32_t abs = f & 0x7fffffffu;
  if (abs >= 0x7f800000u) {  // inf or NaN (keep NaN quiet and non-zero)
    return static_cast<std::uint16_t>(sign | 0x7c00u | (abs > 0x7f800000u ? 0x0200u : 0u));
  }
  if (abs >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // rounds to > max
  if (abs < 0x38800000u) {  // below the smallest normal half: subnormal or zero
    if (abs < 0x33000000u) return static_cast<std::uint16_t>(sign);  // < half of min subnormal
    const std::uint32_t exponent = abs >> 23;
    const std::uint32_t mantissa = (abs & 0x7fffffu) | 0x800000u;
    const std::uint32_t shift = 126u - exponent;  // 14..24
    std::uint32_t half = mantissa >> shift;
    const std::uint32_t remainder = mantissa & ((1u << shift) - 1u);
    const std::uint32_t halfway = 1u << (shift - 1u);
    if (remainder > halfway || (remainder == halfway && (half & 1u))) ++half;
    return static_cast<std::uint16_t>(sign | half);
  }
  // Normal: rebias the exponent (127 -> 15) and round the 23-bit mantissa to 10 bits.
  std::uint32_t half = ((abs - 0x38000000u) >> 13);
  const std::uint32_t remainder = abs & 0x1fffu;
  if (remainder > 0x1000u || (remainder == 0x1000u && (half & 1u))) ++half;
  return static_cast<std::uint16_t>(sign | half);
}

float halfBitsToFloat(std::uint16_t bits) noexcept {
  const std::uint32_t sign = (static_cast<std::uint32_t>(bits) & 0x8000u) << 16;
  const std::uint32_t exponent = (bits >> 10) & 0x1fu;
  const std::uint32_t mantissa = bits & 0x3ffu;
  if (exponent == 0) {  // zero or subnormal: mantissa * 2^-24, exact in float
    const float magnitude = std::ldexp(static_cast<float>(mantissa), -24);
    return sign ? -magnitude : magnitude;
  }
  if (exponent == 31) {
    return std::bit_cast<float>(sign | 0x7f800000u | (mantissa << 13));
  }
  return std::bit_cast<float>(sign | ((exponent + 112u) << 23) | (mantissa << 13));
}

}  // namespace divnav::dds
