// FrameSync (robot_io/frame_sync.hpp): colour + depth + camera info + pose into one observation,
// against values worked out by hand; every refused input counted by its reason.
#include "divnav/robot_io/frame_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace divnav::robot_io {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct Images {
  std::vector<std::uint8_t> color, depth;
};

/// A 4x2 bgr8 image with 2 bytes of row padding (step 14) and a 16UC1 depth image (step 10):
/// pixel (u, v) has colour (b, g, r) = (10u, 20v, 30 + u) and depth (1000 + 100u + v) mm,
/// except pixel (1, 1), which has no reading (0).
Images makeImages() {
  Images im;
  im.color.assign(14 * 2, 0xEE);  // padding bytes stay 0xEE
  im.depth.assign(10 * 2, 0xEE);
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 4; ++u) {
      std::uint8_t* c = im.color.data() + v * 14 + u * 3;
      c[0] = static_cast<std::uint8_t>(10 * u);
      c[1] = static_cast<std::uint8_t>(20 * v);
      c[2] = static_cast<std::uint8_t>(30 + u);
      const std::uint16_t mm =
          (u == 1 && v == 1) ? 0 : static_cast<std::uint16_t>(1000 + 100 * u + v);
      im.depth[static_cast<std::size_t>(v * 10 + u * 2)] = static_cast<std::uint8_t>(mm & 0xff);
      im.depth[static_cast<std::size_t>(v * 10 + u * 2 + 1)] = static_cast<std::uint8_t>(mm >> 8);
    }
  }
  return im;
}

ImageView colorView(const Images& im, std::int64_t t, const char* enc = "bgr8") {
  return {t, 4, 2, 14, enc, false, im.color.data(), im.color.size()};
}
ImageView depthView(const Images& im, std::int64_t t, const char* enc = "16UC1") {
  return {t, 4, 2, 10, enc, false, im.depth.data(), im.depth.size()};
}
CameraInfoView info(std::uint32_t w = 4, std::uint32_t h = 2) {
  return {w, h, {500.0, 0, 1.5, 0, 510.0, 0.5, 0, 0, 1}};
}
Eigen::Matrix4d poseAt(double x, double yaw) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T(0, 3) = x;
  return T;
}

TEST(FrameSync, PairsColourAndDepthWithTheInterpolatedPose) {
  FrameSyncConfig cfg;
  cfg.T_B_C(2, 3) = 0.5;  // camera 0.5 m above the base
  FrameSync sync(cfg);
  const Images im = makeImages();
  ASSERT_FALSE(sync.addCameraInfo(info()));
  ASSERT_FALSE(sync.addPose(1000 * kMs, poseAt(1.0, 0.0)));
  ASSERT_FALSE(sync.addPose(1100 * kMs, poseAt(2.0, 1.0)));
  ASSERT_FALSE(sync.addColor(colorView(im, 1025 * kMs)));
  ASSERT_TRUE(sync.addDepth(depthView(im, 1030 * kMs)));  // 5 ms apart: a pair
  dataflow::ObservationMsg obs;
  const auto stamp = sync.take(obs);
  ASSERT_TRUE(stamp.has_value());
  EXPECT_EQ(*stamp, 1025 * kMs);  // the colour image's stamp
  ASSERT_TRUE(obs.validate()) << obs.validate().toString();
  EXPECT_EQ(obs.width_px, 4);
  EXPECT_EQ(obs.height_px, 2);
  // bgr8 -> rgb, row padding dropped.
  for (int v = 0; v < 2; ++v) {
    for (int u = 0; u < 4; ++u) {
      const std::uint8_t* p = obs.rgb.data() + (v * 4 + u) * 3;
      EXPECT_EQ(p[0], 30 + u);
      EXPECT_EQ(p[1], 20 * v);
      EXPECT_EQ(p[2], 10 * u);
      const float d = obs.depth_m[static_cast<std::size_t>(v * 4 + u)];
      if (u == 1 && v == 1) {
        EXPECT_EQ(d, 0.0f);
      } else {
        EXPECT_FLOAT_EQ(d, (1000 + 100 * u + v) * 0.001f);
      }
    }
  }
  EXPECT_EQ(obs.intrinsics.fx_px, 500.0);
  EXPECT_EQ(obs.intrinsics.fy_px, 510.0);
  EXPECT_EQ(obs.intrinsics.cx_px, 1.5);
  EXPECT_EQ(obs.intrinsics.cy_px, 0.5);
  // t = 1025 ms: a quarter of the way from x=1 (yaw 0) to x=2 (yaw 1): x = 1.25, yaw = 0.25;
  // the camera 0.5 m up.
  EXPECT_NEAR(obs.T_W_C(0, 3), 1.25, 1e-12);
  EXPECT_NEAR(obs.T_W_C(2, 3), 0.5, 1e-12);
  EXPECT_NEAR(std::atan2(obs.T_W_C(1, 0), obs.T_W_C(0, 0)), 0.25, 1e-9);
  EXPECT_EQ(sync.counters().frames, 1u);
  EXPECT_EQ(sync.counters().rejected(), 0u);
  EXPECT_FALSE(sync.take(obs).has_value());  // taken once
}

TEST(FrameSync, MetreDepthKeepsReadingsAndDropsNonFiniteOnes) {
  FrameSync sync({});
  std::vector<float> depth = {1.5f, NAN, -2.0f, INFINITY, 0.25f, 3.0f, 0.0f, 7.5f};
  std::vector<std::uint8_t> bytes(depth.size() * 4);
  std::memcpy(bytes.data(), depth.data(), bytes.size());
  std::vector<std::uint8_t> rgb(4 * 2 * 3, 9);
  sync.addCameraInfo(info());
  sync.addPose(0, Eigen::Matrix4d::Identity());
  ASSERT_FALSE(sync.addColor({10, 4, 2, 12, "rgb8", false, rgb.data(), rgb.size()}));
  ASSERT_TRUE(sync.addDepth({10, 4, 2, 16, "32FC1", false, bytes.data(), bytes.size()}));
  dataflow::ObservationMsg obs;
  ASSERT_TRUE(sync.take(obs));
  const std::vector<float> want = {1.5f, 0.0f, 0.0f, 0.0f, 0.25f, 3.0f, 0.0f, 7.5f};
  EXPECT_EQ(obs.depth_m, want);
}

TEST(FrameSync, BigEndianMillimetresAreSwapped) {
  FrameSync sync({});
  std::vector<std::uint8_t> d(4 * 2 * 2, 0);
  d[0] = 0x04;  // 0x04D2 = 1234 mm, big-endian
  d[1] = 0xD2;
  std::vector<std::uint8_t> rgb(4 * 2 * 3, 1);
  sync.addCameraInfo(info());
  sync.addPose(0, Eigen::Matrix4d::Identity());
  sync.addColor({5, 4, 2, 12, "rgb8", false, rgb.data(), rgb.size()});
  ASSERT_TRUE(sync.addDepth({5, 4, 2, 8, "16UC1", true, d.data(), d.size()}));
  dataflow::ObservationMsg obs;
  ASSERT_TRUE(sync.take(obs));
  EXPECT_FLOAT_EQ(obs.depth_m[0], 1.234f);
}

TEST(FrameSync, RefusedInputsAreCountedByReasonAndChangeNothing) {
  FrameSync sync({});
  const Images im = makeImages();
  std::string why;
  EXPECT_FALSE(sync.addColor(colorView(im, 0, "mono8"), &why));
  EXPECT_EQ(sync.counters().unsupported_encoding, 1u);
  EXPECT_NE(why.find("mono8"), std::string::npos);
  ImageView short_step = colorView(im, 0);
  short_step.step = 11;  // < 4 px x 3 bytes
  EXPECT_FALSE(sync.addColor(short_step, &why));
  ImageView short_data = depthView(im, 0);
  short_data.size = 17;  // step 10 x (2 - 1) + 8 = 18 needed
  EXPECT_FALSE(sync.addDepth(short_data, &why));
  EXPECT_EQ(sync.counters().bad_image, 2u);
  CameraInfoView bad = info();
  bad.k[0] = NAN;
  EXPECT_FALSE(sync.addCameraInfo(bad, &why));
  bad = info();
  bad.k[4] = -1.0;
  EXPECT_FALSE(sync.addCameraInfo(bad, &why));
  EXPECT_EQ(sync.counters().bad_camera_info, 2u);
  Eigen::Matrix4d skew = Eigen::Matrix4d::Identity();
  skew(0, 1) = 0.5;  // not a rotation
  EXPECT_FALSE(sync.addPose(1, skew, &why));
  Eigen::Matrix4d nan_pose = Eigen::Matrix4d::Identity();
  nan_pose(1, 3) = NAN;
  EXPECT_FALSE(sync.addPose(1, nan_pose, &why));
  ASSERT_FALSE(sync.addPose(10 * kMs, Eigen::Matrix4d::Identity()));
  EXPECT_FALSE(sync.addPose(5 * kMs, Eigen::Matrix4d::Identity(), &why));  // out of order
  EXPECT_EQ(sync.counters().bad_pose, 3u);
  // A pair before any camera info: dropped, counted.
  sync.addColor(colorView(im, 10 * kMs));
  EXPECT_FALSE(sync.addDepth(depthView(im, 10 * kMs), &why));
  EXPECT_EQ(sync.counters().no_camera_info, 1u);
  // Camera info of another size.
  sync.addCameraInfo(info(8, 2));
  sync.addColor(colorView(im, 11 * kMs));
  EXPECT_FALSE(sync.addDepth(depthView(im, 11 * kMs), &why));
  EXPECT_EQ(sync.counters().size_mismatch, 1u);
  EXPECT_EQ(sync.counters().frames, 0u);
  // With good info the next pair is a frame: nothing refused before left a trace.
  sync.addCameraInfo(info());
  sync.addColor(colorView(im, 12 * kMs));
  EXPECT_TRUE(sync.addDepth(depthView(im, 12 * kMs)));
  dataflow::ObservationMsg obs;
  EXPECT_TRUE(sync.take(obs));
}

TEST(FrameSync, ImagesTooFarApartArePairedWithNothing) {
  FrameSyncConfig cfg;
  cfg.max_pair_dt_ns = 10 * kMs;
  FrameSync sync(cfg);
  const Images im = makeImages();
  sync.addCameraInfo(info());
  sync.addPose(0, Eigen::Matrix4d::Identity());
  EXPECT_FALSE(sync.addColor(colorView(im, 20 * kMs)));
  EXPECT_FALSE(sync.addDepth(depthView(im, 40 * kMs)));  // 20 ms apart
  EXPECT_FALSE(sync.addColor(colorView(im, 60 * kMs)));  // replaces the colour: unpaired
  EXPECT_EQ(sync.counters().unpaired, 1u);
  EXPECT_TRUE(sync.addDepth(depthView(im, 65 * kMs)));  // pairs with the colour at 60 ms
}

TEST(FrameSync, AFrameWaitsForItsPoseAndIsRefusedWhenThePosesDoNotReachIt) {
  FrameSyncConfig cfg;
  cfg.max_pose_dt_ns = 30 * kMs;
  FrameSync sync(cfg);
  const Images im = makeImages();
  sync.addCameraInfo(info());
  sync.addPose(100 * kMs, poseAt(0.0, 0.0));
  // Newer than every pose by more than the bound: it waits.
  sync.addColor(colorView(im, 200 * kMs));
  EXPECT_FALSE(sync.addDepth(depthView(im, 200 * kMs)));
  // Poses 100 and 260 bracket it, but both are over 30 ms away: refused.
  EXPECT_FALSE(sync.addPose(260 * kMs, poseAt(1.0, 0.0)));
  EXPECT_EQ(sync.counters().pose_too_far, 1u);
  // A frame older than every pose in a full buffer.
  FrameSyncConfig small;
  small.pose_buffer = 2;
  FrameSync s2(small);
  s2.addCameraInfo(info());
  s2.addPose(100 * kMs, poseAt(0.0, 0.0));
  s2.addPose(110 * kMs, poseAt(0.1, 0.0));
  s2.addPose(120 * kMs, poseAt(0.2, 0.0));  // the 100 ms pose leaves the buffer
  s2.addColor(colorView(im, 105 * kMs));
  EXPECT_FALSE(s2.addDepth(depthView(im, 105 * kMs)));
  EXPECT_EQ(s2.counters().pose_too_old, 1u);
  // A frame waiting for its pose when the next frame comes: pose_missing.
  FrameSync s3(cfg);
  s3.addCameraInfo(info());
  s3.addPose(0, poseAt(0.0, 0.0));
  s3.addColor(colorView(im, 500 * kMs));
  EXPECT_FALSE(s3.addDepth(depthView(im, 500 * kMs)));
  s3.addColor(colorView(im, 600 * kMs));
  EXPECT_EQ(s3.counters().pose_missing, 1u);
  // ... and a waiting frame that gets its pose is a frame.
  s3.addDepth(depthView(im, 600 * kMs));
  EXPECT_TRUE(s3.addPose(610 * kMs, poseAt(1.0, 0.0)));
  dataflow::ObservationMsg obs;
  ASSERT_TRUE(s3.take(obs));
  EXPECT_NEAR(obs.T_W_C(0, 3), 1.0 * 600.0 / 610.0, 1e-9);  // 0 at 0 ms, 1 at 610 ms
}

}  // namespace
}  // namespace divnav::robot_io
