// Validated views of IDL samples and the binary16 feature encoding.
#include "divnav/dds/conversions.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/sample.hpp"

namespace divnav::dds {
namespace {

struct ObservationFixture {
  Sample<divnav_msg_Observation> msg;
  std::vector<std::uint8_t> rgb;
  std::vector<float> depth;
  ObservationFixture(std::uint32_t w, std::uint32_t h) : rgb(w * h * 3, 10), depth(w * h, 1.5f) {
    msg->width_px = w;
    msg->height_px = h;
    lend(msg->rgb, rgb.data(), rgb.size());
    lend(msg->depth_m, depth.data(), depth.size());
    msg->fx_px = msg->fy_px = 100.0;
    msg->cx_px = (w - 1) / 2.0;
    msg->cy_px = (h - 1) / 2.0;
    for (int i = 0; i < 16; ++i) msg->T_W_C[i] = (i % 5 == 0) ? 1.0 : 0.0;
  }
};

TEST(ViewObservation, AcceptsAConsistentFrame) {
  ObservationFixture f(64, 48);
  f.msg->T_W_C[3] = 2.5;
  auto view = viewObservation(f.msg.get());
  ASSERT_TRUE(view) << view.status().toString();
  EXPECT_EQ(view->intrinsics.width_px, 64);
  EXPECT_EQ(view->depth.pixelCount(), 64u * 48u);
  EXPECT_EQ(view->rgb.rgb, f.rgb.data());
  EXPECT_DOUBLE_EQ(view->T_W_C(0, 3), 2.5);
}

TEST(ViewObservation, RejectsSizeMismatchesWithTheFieldNamed) {
  ObservationFixture f(64, 48);
  lend(f.msg->depth_m, f.depth.data(), f.depth.size() - 1);
  auto view = viewObservation(f.msg.get());
  ASSERT_FALSE(view);
  EXPECT_EQ(view.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_NE(view.status().message().find("depth"), std::string::npos);

  ObservationFixture g(64, 48);
  g.msg->height_px = 24;  // rgb and depth are for 48 rows
  auto view_g = viewObservation(g.msg.get());
  ASSERT_FALSE(view_g);
  EXPECT_EQ(view_g.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_NE(view_g.status().message().find("rgb"), std::string::npos);

  ObservationFixture z(64, 48);
  z.msg->width_px = 0;
  EXPECT_EQ(viewObservation(z.msg.get()).status().code(), ErrorCode::kInvalidArgument);
}

TEST(ViewObservation, RejectsBadPosesAndIntrinsics) {
  ObservationFixture f(64, 48);
  f.msg->T_W_C[0] = 2.0;  // scaled, not a rotation
  EXPECT_EQ(viewObservation(f.msg.get()).status().code(), ErrorCode::kBadPose);
  ObservationFixture g(64, 48);
  g.msg->T_W_C[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(viewObservation(g.msg.get()));
  ObservationFixture h(64, 48);
  h.msg->fx_px = -1.0;
  EXPECT_FALSE(viewObservation(h.msg.get()));
}

TEST(FillObservationMessage, RoundTripsThroughViewObservation) {
  std::vector<std::uint8_t> rgb(32 * 24 * 3, 7);
  std::vector<float> depth(32 * 24, 2.0f);
  const CameraIntrinsics K = CameraIntrinsics::fromHorizontalFov(32, 24, 79.0);
  Eigen::Matrix4d T_W_C = Eigen::Matrix4d::Identity();
  T_W_C(0, 3) = 1.5;
  divnav_msg_Header header{};
  header.source_seq = 11;
  Sample<divnav_msg_Observation> msg;
  ASSERT_TRUE(fillObservationMessage(RgbImageView{rgb.data(), 32, 24},
                                     DepthImageView{depth.data(), 32, 24}, K, T_W_C, "camera",
                                     header, msg.get()));
  EXPECT_EQ(msg->header.source_seq, 11u);
  EXPECT_STREQ(msg->frame_id, "camera");
  auto view = viewObservation(msg.get());
  ASSERT_TRUE(view) << view.status().toString();
  EXPECT_EQ(view->rgb.rgb, rgb.data());
  EXPECT_EQ(view->depth.depth_m, depth.data());
  EXPECT_DOUBLE_EQ(view->intrinsics.fx_px, K.fx_px);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_EQ(view->T_W_C(r, c), T_W_C(r, c));
  }
}

TEST(FillObservationMessage, RejectsDisagreeingSizesAndLeavesTheMessageAlone) {
  std::vector<std::uint8_t> rgb(32 * 24 * 3, 7);
  std::vector<float> depth(32 * 24, 2.0f);
  const CameraIntrinsics K = CameraIntrinsics::fromHorizontalFov(16, 12, 79.0);  // wrong size
  Sample<divnav_msg_Observation> msg;
  msg->width_px = 99;
  const Status s =
      fillObservationMessage(RgbImageView{rgb.data(), 32, 24}, DepthImageView{depth.data(), 32, 24},
                             K, Eigen::Matrix4d::Identity(), "camera", {}, msg.get());
  EXPECT_EQ(s.code(), ErrorCode::kSizeMismatch);
  EXPECT_EQ(msg->width_px, 99u);
  EXPECT_EQ(msg->rgb._buffer, nullptr);
  Eigen::Matrix4d bad = Eigen::Matrix4d::Identity();
  bad(0, 0) = -1.0;  // a reflection, det < 0
  const CameraIntrinsics K2 = CameraIntrinsics::fromHorizontalFov(32, 24, 79.0);
  EXPECT_EQ(
      fillObservationMessage(RgbImageView{rgb.data(), 32, 24}, DepthImageView{depth.data(), 32, 24},
                             K2, bad, "camera", {}, msg.get())
          .code(),
      ErrorCode::kBadPose);
  EXPECT_EQ(msg->rgb._buffer, nullptr);
}

TEST(ViewPatchEmbeddings, ChecksDimensionsAndContents) {
  std::vector<float> data(2 * 3 * 4, 0.5f);
  Sample<divnav_msg_PatchEmbeddings> msg;
  msg->grid_rows = 2;
  msg->grid_cols = 3;
  msg->dim = 4;
  lend(msg->data, data.data(), data.size());
  auto grid = viewPatchEmbeddings(msg.get());
  ASSERT_TRUE(grid) << grid.status().toString();
  EXPECT_EQ(grid->patchCount(), 6u);
  msg->dim = 5;
  EXPECT_EQ(viewPatchEmbeddings(msg.get()).status().code(), ErrorCode::kSizeMismatch);
  msg->dim = 0;
  EXPECT_EQ(viewPatchEmbeddings(msg.get()).status().code(), ErrorCode::kInvalidArgument);
  msg->dim = 4;
  data[5] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(viewPatchEmbeddings(msg.get()));
}

TEST(HalfFloat, EveryNonNanHalfRoundTripsExactly) {
  int checked = 0;
  for (std::uint32_t bits = 0; bits <= 0xffffu; ++bits) {
    const auto h = static_cast<std::uint16_t>(bits);
    const float f = halfBitsToFloat(h);
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(halfBitsToFloat(floatToHalfBits(f))));
      continue;
    }
    ASSERT_EQ(floatToHalfBits(f), h) << "bits " << bits << " value " << f;
    ++checked;
  }
  EXPECT_EQ(checked, 65536 - 2 * 1023);  // all but the NaN payloads
}

TEST(HalfFloat, KnownValuesAndRounding) {
  EXPECT_EQ(floatToHalfBits(1.0f), 0x3c00u);
  EXPECT_EQ(floatToHalfBits(-2.0f), 0xc000u);
  EXPECT_EQ(floatToHalfBits(65504.0f), 0x7bffu);               // largest half
  EXPECT_EQ(floatToHalfBits(65520.0f), 0x7c00u);               // rounds up to inf
  EXPECT_EQ(floatToHalfBits(std::ldexp(1.0f, -24)), 0x0001u);  // smallest subnormal
  EXPECT_EQ(floatToHalfBits(std::ldexp(1.0f, -26)), 0x0000u);  // below half of it -> 0
  // 1 + 2^-11 lies exactly between 1 and the next half (1 + 2^-10): ties to even -> 1.
  EXPECT_EQ(floatToHalfBits(1.0f + std::ldexp(1.0f, -11)), 0x3c00u);
  // 1 + 3 * 2^-11 lies between 1 + 2^-10 (odd) and 1 + 2^-9 (even): ties to even -> up.
  EXPECT_EQ(floatToHalfBits(1.0f + 3.0f * std::ldexp(1.0f, -11)), 0x3c02u);
  EXPECT_EQ(floatToHalfBits(std::numeric_limits<float>::infinity()), 0x7c00u);
  EXPECT_TRUE(std::isnan(halfBitsToFloat(floatToHalfBits(std::nanf("")))));
  // Rounding error of normal values is at most half an ulp (2^-11 relative).
  for (float x = -3.0f; x < 3.0f; x += 0.001237f) {
    const float back = halfBitsToFloat(floatToHalfBits(x));
    EXPECT_LE(std::fabs(back - x), std::fabs(x) * std::ldexp(1.0f, -11) + std::ldexp(1.0f, -25));
  }
}

TEST(Lend, PointsTheSequenceAtCallerMemoryWithoutRelease) {
  std::vector<float> v(10, 1.0f);
  dds_sequence_float seq{};
  lend(seq, v.data(), v.size());
  EXPECT_EQ(seq._buffer, v.data());
  EXPECT_EQ(seq._length, 10u);
  EXPECT_FALSE(seq._release);
  EXPECT_EQ(view(seq).size(), 10u);
  dds_sequence_float empty{};
  EXPECT_TRUE(view(empty).empty());
}

}  // namespace
}  // namespace divnav::dds
