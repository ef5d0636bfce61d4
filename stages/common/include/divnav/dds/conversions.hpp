#pragma once
/// @file conversions.hpp
/// IDL samples <-> pipeline types: sequence views, lending caller memory to a sample, validated
/// views of Observation and PatchEmbeddings, headers, binary16 feature bits. Thread safe (pure
/// functions on caller data) unless said otherwise.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>

#include "DivNav.h"
#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/depth_image.hpp"
#include "divnav/core/patch_grid.hpp"
#include "divnav/core/rgb_image.hpp"
#include "divnav/core/status.hpp"
#include "divnav/runtime/clock.hpp"
#include "divnav/runtime/stage_health.hpp"

namespace divnav::dds {

/// Read-only view of an idlc sequence's current elements.
template <typename Seq>
auto view(const Seq& seq) noexcept {
  using Element = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<const Element>(seq._buffer, seq._buffer == nullptr ? 0 : seq._length);
}

/// Points `seq` at caller memory without copying (_release = false: Cyclone never frees or
/// reallocates it). The memory must outlive every write of the sample. Do not take into a sample
/// holding lent sequences (a take may reallocate a sequence that is too small).
template <typename Seq, typename Element>
void lend(Seq& seq, Element* data, std::size_t count) noexcept {
  seq._buffer = data;
  seq._length = static_cast<std::uint32_t>(count);
  seq._maximum = static_cast<std::uint32_t>(count);
  seq._release = false;
}

/// Sets a Header: own seq, source stamp/seq, publish time (CLOCK_MONOTONIC now).
void fillHeader(divnav_msg_Header& header, std::int64_t source_stamp_ns, std::uint64_t source_seq,
                std::uint64_t seq);
using runtime::monotonicNowNs;  ///< CLOCK_MONOTONIC ns (same-host latency stamps).

/// An Observation as pipeline views (pointing into the sample: valid while it lives).
struct ObservationView {
  RgbImageView rgb;
  DepthImageView depth;
  CameraIntrinsics intrinsics;
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();
};

/// Checks an Observation and views it: sizes positive, rgb = W*H*3 bytes, depth = W*H floats,
/// intrinsics valid (CameraIntrinsics::validate), T_W_C a finite rigid transform. Errors name the
/// field (kSizeMismatch, kNonFinite, kBadPose, kInvalidArgument) and change nothing.
Expected<ObservationView> viewObservation(const divnav_msg_Observation& msg);

/// The inverse of viewObservation for a publisher (sim or camera driver): checks that rgb, depth
/// and intrinsics have one size and that T_W_C is rigid, then fills `out`, lending the image
/// buffers (no copy; they must outlive the write). On error `out` is unchanged.
Status fillObservationMessage(const RgbImageView& rgb, const DepthImageView& depth,
                              const CameraIntrinsics& intrinsics, const Eigen::Matrix4d& T_W_C,
                              const char* frame_id, const divnav_msg_Header& header,
                              divnav_msg_Observation& out);

/// Checks PatchEmbeddings (rows, cols, dim > 0, data = rows*cols*dim, dim <= kMaxFeatureDim,
/// PatchGridView::validate) and views it.
Expected<PatchGridView> viewPatchEmbeddings(const divnav_msg_PatchEmbeddings& msg);

/// Fills a StageHealth message from the runtime counters. `stage` is truncated to the IDL bound.
void toHealthMessage(const runtime::StageHealthSnapshot& health, const char* stage,
                     divnav_msg_StageState state, std::int64_t stamp_ns,
                     divnav_msg_StageHealth& out) noexcept;

/// IEEE 754 binary16 bits of `value`, round to nearest even; overflow -> inf, NaN kept NaN.
std::uint16_t floatToHalfBits(float value) noexcept;
/// The float a binary16 bit pattern stands for (exact).
float halfBitsToFloat(std::uint16_t bits) noexcept;

}  // namespace divnav::dds
