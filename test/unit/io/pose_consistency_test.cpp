#include "divnav/io/pose_consistency.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>

#include "divnav/io/rgbd_sequence.hpp"
#include "io_test_support.hpp"

namespace divnav::io {
namespace {

using test_support::renderPlaneDepth;

RgbdFrameData wallFrame(const Eigen::Matrix4d& T_W_C) {
  RgbdFrameData f;
  f.intrinsics.fx_px = f.intrinsics.fy_px = 500.0;
  f.intrinsics.cx_px = 159.5;
  f.intrinsics.cy_px = 119.5;
  f.width_px = f.intrinsics.width_px = 320;
  f.height_px = f.intrinsics.height_px = 240;
  f.T_W_C = T_W_C;
  // A wall z_W = 4 facing the cameras (which look along +z_W).
  f.depth_m = renderPlaneDepth(f.intrinsics, T_W_C, Eigen::Vector3d::UnitZ(), 4.0);
  return f;
}

Eigen::Matrix4d rollAndShift(double roll_rad, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).matrix();
  T.block<3, 1>(0, 3) = t;
  return T;
}

TEST(PoseConsistency, ExactPosesGiveZeroResidual) {
  const RgbdFrameData a = wallFrame(rollAndShift(0.0, {0.0, 0.0, 0.0}));
  // Rolled about the optical axis and moved: the wall stays fronto-parallel (depth 3.5 in B).
  const RgbdFrameData b = wallFrame(rollAndShift(0.17, {0.2, -0.1, 0.5}));
  auto r = checkPoseConsistency(a, b);
  ASSERT_TRUE(r) << r.status().toString();
  EXPECT_GT(r->overlap, 5000u);
  EXPECT_EQ(r->occluded, 0u);
  EXPECT_LT(r->median_abs_residual_m, 1e-5);
}

TEST(PoseConsistency, WrongPoseGivesTheDepthError) {
  const RgbdFrameData a = wallFrame(rollAndShift(0.0, {0.0, 0.0, 0.0}));
  RgbdFrameData b = wallFrame(rollAndShift(0.17, {0.2, -0.1, 0.5}));
  b.T_W_C(2, 3) += 0.3;  // pose says 0.3 m closer to the wall than where the depth was taken
  auto r = checkPoseConsistency(a, b);
  ASSERT_TRUE(r) << r.status().toString();
  EXPECT_NEAR(r->median_abs_residual_m, 0.3, 1e-4);
}

TEST(PoseConsistency, RejectsBadInput) {
  const RgbdFrameData a = wallFrame(Eigen::Matrix4d::Identity());
  RgbdFrameData b = a;
  b.depth_m.resize(10);
  EXPECT_EQ(checkPoseConsistency(a, b).status().code(), ErrorCode::kSizeMismatch);
  b = a;
  b.T_W_C(3, 3) = 2.0;
  EXPECT_EQ(checkPoseConsistency(a, b).status().code(), ErrorCode::kBadPose);
  b = wallFrame(rollAndShift(0.0, {0.0, 0.0, 10.0}));  // behind the wall, looking away
  EXPECT_EQ(checkPoseConsistency(a, b).status().code(), ErrorCode::kInvalidArgument);
  PoseConsistencyConfig config;
  config.pixel_stride = 0;
  EXPECT_EQ(checkPoseConsistency(a, a, config).status().code(), ErrorCode::kInvalidArgument);
}

enum class PoseMistake { kNone, kInverted, kOpenGlCamera };

/// Median residual of the pair (i, j) of a real folder, with the poses optionally mangled the
/// way a convention mistake would: read T_C_W as T_W_C, or take a camera frame with y up and z
/// backwards (OpenGL) for OpenCV's. Returns 1e9 when the frames do not overlap at all.
double pairMedian(const RgbdSequence& seq, std::size_t i, std::size_t j, PoseMistake mistake,
                  double shift_b_forward_m = 0.0) {
  auto a = seq.frame(i);
  auto b = seq.frame(j);
  EXPECT_TRUE(a && b);
  if (!a || !b) return 1e9;
  for (RgbdFrameData* f : {&*a, &*b}) {
    if (mistake == PoseMistake::kInverted) {
      f->T_W_C = f->T_W_C.inverse().eval();
    } else if (mistake == PoseMistake::kOpenGlCamera) {
      f->T_W_C = (f->T_W_C * Eigen::Vector4d(1.0, -1.0, -1.0, 1.0).asDiagonal()).eval();
    }
  }
  // Moves B's pose along its optical axis: the depth B measured no longer matches its pose.
  b->T_W_C.block<3, 1>(0, 3) += shift_b_forward_m * b->T_W_C.block<3, 1>(0, 2);
  auto r = checkPoseConsistency(*a, *b);
  if (!r) return 1e9;
  std::printf("%s %zu->%zu: median |dz| %.4f m over %zu points (%zu occluded)%s%s\n",
              rgbdFormatName(seq.format()), i, j, r->median_abs_residual_m, r->overlap, r->occluded,
              mistake == PoseMistake::kInverted       ? " [inverted poses]"
              : mistake == PoseMistake::kOpenGlCamera ? " [OpenGL camera axes]"
                                                      : "",
              shift_b_forward_m != 0.0 ? " [B shifted]" : "");
  EXPECT_GT(r->overlap, 10000u);
  return r->median_abs_residual_m;
}

TEST(PoseConsistencyReal, Open3dPosesAreExact) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, test_support::open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  for (std::size_t i = 0; i + 1 < seq->size(); ++i) {
    EXPECT_LT(pairMedian(*seq, i, i + 1, PoseMistake::kNone), 0.02);
  }
  EXPECT_LT(pairMedian(*seq, 0, 4, PoseMistake::kNone), 0.02);
}

TEST(PoseConsistencyReal, Slambook2PosesAreApproximatelyRight) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, test_support::slambook2Dir());
  ASSERT_TRUE(seq) << seq.status().toString();
  for (std::size_t i = 0; i + 1 < seq->size(); ++i) {
    EXPECT_LT(pairMedian(*seq, i, i + 1, PoseMistake::kNone), 0.3);
  }
}

TEST(PoseConsistencyReal, CheckSeesAPoseErrorOnRealData) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, test_support::open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  const double shifted = pairMedian(*seq, 0, 1, PoseMistake::kNone, 0.1);
  EXPECT_GT(shifted, 0.07);
  EXPECT_LT(shifted, 0.13);
}

TEST(PoseConsistencyReal, ConventionMistakesAreDetected) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, test_support::open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  EXPECT_GT(pairMedian(*seq, 0, 4, PoseMistake::kInverted), 0.05);
  EXPECT_GT(pairMedian(*seq, 0, 4, PoseMistake::kOpenGlCamera), 0.05);
}

}  // namespace
}  // namespace divnav::io
