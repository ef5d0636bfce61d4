#include "divnav/core/camera_intrinsics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace divnav {
namespace {

TEST(CameraIntrinsics, FromHorizontalFov) {
  // 90 deg HFOV on 640 px: fx = 320 / tan(45 deg) = 320 (OneMap's sim camera).
  const auto k = CameraIntrinsics::fromHorizontalFov(640, 640, 90.0);
  EXPECT_NEAR(k.fx_px, 320.0, 1e-9);
  EXPECT_NEAR(k.fy_px, 320.0, 1e-9);
  EXPECT_DOUBLE_EQ(k.cx_px, 319.5);
  EXPECT_TRUE(k.validate().isOk());
}

TEST(CameraIntrinsics, RejectsBadValues) {
  auto k = CameraIntrinsics::fromHorizontalFov(256, 256, 79.0);
  k.fx_px = -1.0;
  EXPECT_EQ(k.validate().code(), ErrorCode::kInvalidArgument);
  k.fx_px = NAN;
  EXPECT_EQ(k.validate().code(), ErrorCode::kNonFinite);
  k = CameraIntrinsics::fromHorizontalFov(256, 256, 79.0);
  k.width_px = 0;
  EXPECT_EQ(k.validate().code(), ErrorCode::kInvalidArgument);
  // The principal point of another resolution (outside this image) is refused; the edges are fine.
  k = CameraIntrinsics::fromHorizontalFov(256, 256, 79.0);
  k.cx_px = 256.0;
  k.cy_px = 0.0;
  EXPECT_TRUE(k.validate().isOk());
  k.cx_px = 512.0;
  EXPECT_EQ(k.validate().code(), ErrorCode::kInvalidArgument);
  k.cx_px = 128.0;
  k.cy_px = -1.0;
  EXPECT_EQ(k.validate().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav
