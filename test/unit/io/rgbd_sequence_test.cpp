#include "divnav/io/rgbd_sequence.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "divnav/core/rigid_pose.hpp"
#include "io_test_support.hpp"

namespace divnav::io {
namespace {

using test_support::open3dDir;
using test_support::readLines;
using test_support::ScratchDir;
using test_support::slambook2Dir;
using test_support::writeLines;
using test_support::writeText;
using ::testing::HasSubstr;

/// Decodes a binary 16-bit PGM by hand (big-endian samples, as the Netpbm format says), so the
/// reader's OpenCV path is checked against an independent decoder.
std::vector<std::uint16_t> decodePgm16(const std::filesystem::path& path, int* w, int* h) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  int maxval = 0;
  in >> magic >> *w >> *h >> maxval;
  in.get();  // the single whitespace after the header
  EXPECT_EQ(magic, "P5");
  EXPECT_GT(maxval, 255);
  std::vector<std::uint16_t> values(static_cast<std::size_t>(*w) * *h);
  for (auto& v : values) {
    const int hi = in.get();
    const int lo = in.get();
    v = static_cast<std::uint16_t>((hi << 8) | lo);
  }
  EXPECT_TRUE(in.good());
  return values;
}

struct DepthStats {
  double valid_fraction = 0.0;
  double median_m = 0.0;
  double max_m = 0.0;
  bool all_finite_nonnegative = true;
};

DepthStats depthStats(const RgbdFrameData& f) {
  DepthStats s;
  std::vector<float> valid;
  for (float d : f.depth_m) {
    if (!std::isfinite(d) || d < 0.0f) s.all_finite_nonnegative = false;
    if (d > 0.0f) valid.push_back(d);
  }
  s.valid_fraction = static_cast<double>(valid.size()) / static_cast<double>(f.depth_m.size());
  if (!valid.empty()) {
    std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
    s.median_m = valid[valid.size() / 2];
    s.max_m = *std::max_element(valid.begin(), valid.end());
  }
  return s;
}

TEST(RgbdFormat, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(*parseRgbdFormat("slambook2"), RgbdFormat::kSlambook2);
  EXPECT_EQ(*parseRgbdFormat("open3d"), RgbdFormat::kOpen3d);
  EXPECT_STREQ(rgbdFormatName(RgbdFormat::kOpen3d), "open3d");
  const auto bad = parseRgbdFormat("tum");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("slambook2 or open3d"));
}

TEST(RgbdSequenceSlambook2, OpensRealFolder) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir());
  ASSERT_TRUE(seq) << seq.status().toString();
  EXPECT_EQ(seq->size(), 5u);
  const CameraIntrinsics& k = seq->intrinsics();
  EXPECT_EQ(k.fx_px, 518.0);
  EXPECT_EQ(k.fy_px, 519.0);
  EXPECT_EQ(k.cx_px, 325.5);
  EXPECT_EQ(k.cy_px, 253.5);
  EXPECT_EQ(k.width_px, 640);
  EXPECT_EQ(k.height_px, 480);
  EXPECT_EQ(seq->depthScale(), 1000.0);
}

TEST(RgbdSequenceSlambook2, FirstPoseMatchesFileExactly) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir());
  ASSERT_TRUE(seq) << seq.status().toString();
  // First line of pose.txt: -0.228993 0.00645704 0.0287837 -0.0004327 -0.113131 -0.0326832 0.993042
  const auto expected = transformFromTranslationQuaternion(
      -0.228993, 0.00645704, 0.0287837, -0.0004327, -0.113131, -0.0326832, 0.993042);
  ASSERT_TRUE(expected);
  EXPECT_EQ(seq->pose(0), *expected);
  EXPECT_EQ(seq->pose(0)(0, 3), -0.228993);
  EXPECT_EQ(seq->pose(0)(1, 3), 0.00645704);
  EXPECT_EQ(seq->pose(0)(2, 3), 0.0287837);
  // Last line: -1.55819 -0.301094 1.6215 ...
  EXPECT_EQ(seq->pose(4)(0, 3), -1.55819);
  EXPECT_EQ(seq->pose(4)(2, 3), 1.6215);
}

TEST(RgbdSequenceSlambook2, FramesHavePlausibleDepthAndColour) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir());
  ASSERT_TRUE(seq) << seq.status().toString();
  for (std::size_t i = 0; i < seq->size(); ++i) {
    auto f = seq->frame(i);
    ASSERT_TRUE(f) << f.status().toString();
    EXPECT_EQ(f->index, i);
    EXPECT_EQ(f->file_number, static_cast<int>(i) + 1);
    EXPECT_EQ(f->width_px, 640);
    EXPECT_EQ(f->height_px, 480);
    ASSERT_EQ(f->depth_m.size(), 640u * 480u);
    ASSERT_EQ(f->rgb.size(), 3u * 640u * 480u);
    EXPECT_EQ(f->T_W_C, seq->pose(i));
    const DepthStats s = depthStats(*f);
    EXPECT_TRUE(s.all_finite_nonnegative);
    EXPECT_GT(s.valid_fraction, 0.4) << "frame " << i;  // ~30 % holes are documented
    EXPECT_GT(s.median_m, 0.5);
    EXPECT_LT(s.median_m, 6.0);
    EXPECT_LT(s.max_m, 10.0);  // millimetres read as metres would give thousands
  }
}

TEST(RgbdSequenceSlambook2, DepthEqualsIndependentPgmDecodeInMetres) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir());
  ASSERT_TRUE(seq) << seq.status().toString();
  auto f = seq->frame(2);
  ASSERT_TRUE(f) << f.status().toString();
  int w = 0;
  int h = 0;
  const std::vector<std::uint16_t> raw = decodePgm16(slambook2Dir() / "depth_3.pgm", &w, &h);
  ASSERT_EQ(w, 640);
  ASSERT_EQ(h, 480);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (f->depth_m[i] != static_cast<float>(raw[i] / 1000.0)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(RgbdSequenceSlambook2, ColourIsRgbOrder) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir());
  ASSERT_TRUE(seq) << seq.status().toString();
  auto f = seq->frame(0);
  ASSERT_TRUE(f) << f.status().toString();
  const cv::Mat bgr = cv::imread((slambook2Dir() / "color_1.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(bgr.cols, 640);
  std::size_t mismatches = 0;
  bool any_non_grey = false;
  for (int v = 0; v < bgr.rows; ++v) {
    for (int u = 0; u < bgr.cols; ++u) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
      const std::uint8_t* q = &f->rgb[3 * (static_cast<std::size_t>(v) * 640 + u)];
      if (q[0] != p[2] || q[1] != p[1] || q[2] != p[0]) ++mismatches;
      any_non_grey = any_non_grey || p[0] != p[2];
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_TRUE(any_non_grey);  // otherwise the test could not tell RGB from BGR
}

TEST(RgbdSequenceOpen3d, OpensRealFolder) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  EXPECT_EQ(seq->size(), 5u);
  const CameraIntrinsics& k = seq->intrinsics();
  EXPECT_EQ(k.fx_px, 525.0);
  EXPECT_EQ(k.fy_px, 525.0);
  EXPECT_EQ(k.cx_px, 319.5);
  EXPECT_EQ(k.cy_px, 239.5);
  EXPECT_EQ(k.width_px, 640);
  EXPECT_EQ(k.height_px, 480);
}

TEST(RgbdSequenceOpen3d, FirstPoseMatchesFileExactly) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  Eigen::Matrix4d expected;
  expected << -0.2739592186924325, 0.021819345900466677, -0.9614937663021573, -0.31057997014702826,
      8.33962904204855e-19, -0.9997426093226981, -0.02268733357278151, 0.5730122438481298,
      -0.9617413095492113, -0.006215404179813816, 0.27388870414358013, 2.1264800183565487, 0.0, 0.0,
      0.0, 1.0;
  EXPECT_EQ(seq->pose(0), expected);
  EXPECT_EQ(seq->pose(4)(1, 3), 0.6707236492079441);
}

TEST(RgbdSequenceOpen3d, FramesHavePlausibleDepth) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  RgbdFrameData f;
  for (std::size_t i = 0; i < seq->size(); ++i) {
    ASSERT_TRUE(seq->readFrame(i, &f).isOk());
    EXPECT_EQ(f.file_number, static_cast<int>(i));
    EXPECT_EQ(f.width_px, 640);
    EXPECT_EQ(f.height_px, 480);
    const DepthStats s = depthStats(f);
    EXPECT_TRUE(s.all_finite_nonnegative);
    EXPECT_GT(s.valid_fraction, 0.8) << "frame " << i;  // synthetic: ~13 % holes
    EXPECT_GT(s.median_m, 0.5);
    EXPECT_LT(s.median_m, 6.0);
    EXPECT_LT(s.max_m, 10.0);
  }
}

TEST(RgbdSequence, ReadFrameReusesBuffersAndLeavesOutputOnError) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir());
  ASSERT_TRUE(seq) << seq.status().toString();
  RgbdFrameData f;
  ASSERT_TRUE(seq->readFrame(0, &f).isOk());
  const float* depth_data = f.depth_m.data();
  const std::uint8_t* rgb_data = f.rgb.data();
  ASSERT_TRUE(seq->readFrame(1, &f).isOk());
  EXPECT_EQ(f.depth_m.data(), depth_data);
  EXPECT_EQ(f.rgb.data(), rgb_data);
  EXPECT_EQ(f.index, 1u);
  const std::vector<float> before = f.depth_m;
  const Status s = seq->readFrame(5, &f);
  EXPECT_EQ(s.code(), ErrorCode::kOutOfRange);
  EXPECT_EQ(f.index, 1u);
  EXPECT_EQ(f.depth_m, before);
  EXPECT_EQ(seq->readFrame(0, nullptr).code(), ErrorCode::kInvalidArgument);
}

TEST(RgbdSequence, MissingFolderIsIoError) {
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, "/nonexistent/divnav/folder");
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kIo);
  EXPECT_THAT(seq.status().message(), HasSubstr("/nonexistent/divnav/folder"));
}

TEST(RgbdSequence, EmptyFolderSaysWhatFilesAreExpected) {
  ScratchDir dir;
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kIo);
  EXPECT_THAT(seq.status().message(), HasSubstr("color_1.png"));
}

TEST(RgbdSequence, WrongFormatForFolderFails) {
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, slambook2Dir());
  ASSERT_FALSE(seq);
  EXPECT_THAT(seq.status().message(), HasSubstr("color_00000.jpg"));
}

// ---- Broken copies of the real folders -------------------------------------------------------

TEST(RgbdSequence, PoseFileWithCrLfAndCommentsGivesTheSamePoses) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  std::string text = "# tx ty tz qx qy qz qw\r\n\r\n";
  for (const auto& line : readLines(slambook2Dir() / "pose.txt")) text += line + "\r\n";
  writeText(dir.path() / "pose.txt", text + "\r\n");
  auto edited = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  auto original = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir());
  ASSERT_TRUE(edited) << edited.status().toString();
  ASSERT_TRUE(original);
  ASSERT_EQ(edited->size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(edited->pose(i), original->pose(i));
}

TEST(RgbdSequenceBroken, MissingPoseLine) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  auto lines = readLines(dir.path() / "pose.txt");
  ASSERT_EQ(lines.size(), 5u);
  lines.pop_back();
  writeLines(dir.path() / "pose.txt", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_THAT(seq.status().message(), HasSubstr("pose.txt has 4 poses"));
  EXPECT_THAT(seq.status().message(), HasSubstr("5 frames"));
}

TEST(RgbdSequenceBroken, GarbageNumberInPoseLine) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  auto lines = readLines(dir.path() / "pose.txt");
  lines[1] = "-0.50237 -0.0661803 0.32abc -0.00152174 -0.32441 -0.0783827 0.942662";
  writeLines(dir.path() / "pose.txt", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kParse);
  EXPECT_THAT(seq.status().message(), HasSubstr("pose.txt line 2"));
  EXPECT_THAT(seq.status().message(), HasSubstr("0.32abc"));
}

TEST(RgbdSequenceBroken, PoseLineWithTooFewFields) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  auto lines = readLines(dir.path() / "pose.txt");
  lines[3] = "-1.41952 -0.279885 1.43657 -0.00926933 -0.222761 -0.0567118";
  writeLines(dir.path() / "pose.txt", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kParse);
  EXPECT_THAT(seq.status().message(), HasSubstr("line 4 has 6 fields"));
}

TEST(RgbdSequenceBroken, NonUnitQuaternion) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  auto lines = readLines(dir.path() / "pose.txt");
  lines[0] = "0 0 0 0.5 0.5 0.5 0.9";
  writeLines(dir.path() / "pose.txt", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kBadPose);
  EXPECT_THAT(seq.status().message(), HasSubstr("pose.txt line 1"));
}

TEST(RgbdSequenceBroken, EightBitDepth) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  const cv::Mat eight_bit(480, 640, CV_8UC1, cv::Scalar(100));
  ASSERT_TRUE(cv::imwrite((dir.path() / "depth_3.pgm").string(), eight_bit));
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_TRUE(seq) << seq.status().toString();
  EXPECT_TRUE(seq->frame(1));
  auto f = seq->frame(2);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kParse);
  EXPECT_THAT(f.status().message(), HasSubstr("depth_3.pgm is 8-bit"));
  EXPECT_THAT(f.status().message(), HasSubstr("16-bit"));
}

TEST(RgbdSequenceBroken, UnreadableDepth) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  writeText(dir.path() / "depth_2.pgm", "not an image");
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_TRUE(seq) << seq.status().toString();
  auto f = seq->frame(1);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kIo);
  EXPECT_THAT(f.status().message(), HasSubstr("depth_2.pgm"));
}

TEST(RgbdSequenceBroken, TruncatedPngDepthAndJpegColour) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  const std::string depth = test_support::readText(open3dDir() / "depth_00001.png");
  writeText(dir.path() / "depth_00001.png", depth.substr(0, depth.size() / 3));
  const std::string colour = test_support::readText(open3dDir() / "color_00002.jpg");
  writeText(dir.path() / "color_00002.jpg", colour.substr(0, 200));
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_TRUE(seq) << seq.status().toString();
  auto f1 = seq->frame(1);
  ASSERT_FALSE(f1);
  EXPECT_THAT(f1.status().message(), HasSubstr("depth_00001.png"));
  auto f2 = seq->frame(2);
  ASSERT_FALSE(f2);
  EXPECT_THAT(f2.status().message(), HasSubstr("color_00002.jpg"));
  EXPECT_TRUE(seq->frame(3));
}

TEST(RgbdSequenceBroken, MissingDepthFile) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  std::filesystem::remove(dir.path() / "depth_4.pgm");
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kIo);
  EXPECT_THAT(seq.status().message(), HasSubstr("depth_4.pgm is missing"));
}

TEST(RgbdSequenceBroken, ColourSizeDiffersFromDepth) {
  ScratchDir dir;
  dir.copyFrom(slambook2Dir());
  const cv::Mat small(240, 320, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite((dir.path() / "color_2.png").string(), small));
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, dir.path());
  ASSERT_TRUE(seq) << seq.status().toString();
  auto f = seq->frame(1);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_THAT(f.status().message(), HasSubstr("color_2.png is 320x240"));
}

TEST(RgbdSequenceBroken, IntrinsicsOverrideIsUsedAndCheckedAgainstImages) {
  ScratchDir dir;
  writeText(dir.path() / "k.json",
            R"({"width": 640, "height": 480, "fx": 520.5, "fy": 521.0, "cx": 320.0, "cy": 240.0})");
  RgbdSequenceOptions options;
  options.intrinsics_override_path = dir.path() / "k.json";
  auto seq = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir(), options);
  ASSERT_TRUE(seq) << seq.status().toString();
  EXPECT_EQ(seq->intrinsics().fx_px, 520.5);
  EXPECT_EQ(seq->intrinsics().cy_px, 240.0);
  auto f = seq->frame(0);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->intrinsics.fx_px, 520.5);

  writeText(dir.path() / "k.json",
            R"({"width": 320, "height": 240, "fx": 260, "fy": 260, "cx": 160, "cy": 120})");
  auto small = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir(), options);
  ASSERT_TRUE(small) << small.status().toString();
  auto g = small->frame(0);
  ASSERT_FALSE(g);
  EXPECT_EQ(g.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_THAT(g.status().message(), HasSubstr("intrinsics are for 320x240"));

  writeText(dir.path() / "k.json", R"({"width": 640, "height": 480, "fx": 520})");
  auto partial = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir(), options);
  ASSERT_FALSE(partial);
  EXPECT_EQ(partial.status().code(), ErrorCode::kParse);
  EXPECT_THAT(partial.status().message(), HasSubstr("\"fy\""));

  writeText(dir.path() / "k.json", R"({"width": 640, "height": 480, "fx": -1, "fy": 1,
                                       "cx": 1, "cy": 1})");
  auto negative = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir(), options);
  ASSERT_FALSE(negative);
  EXPECT_EQ(negative.status().code(), ErrorCode::kInvalidArgument);

  writeText(dir.path() / "k.json", "{ not json");
  auto garbage = RgbdSequence::open(RgbdFormat::kSlambook2, slambook2Dir(), options);
  ASSERT_FALSE(garbage);
  EXPECT_EQ(garbage.status().code(), ErrorCode::kParse);
}

TEST(RgbdSequenceBroken, Open3dNonRigidPose) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  auto lines = readLines(dir.path() / "trajectory.log");
  ASSERT_EQ(lines.size(), 25u);
  lines[11] = "0.0 0.0 2.0 1.0";  // frame 2, first matrix row (its header is line 11)
  writeLines(dir.path() / "trajectory.log", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_TRUE(seq.status().code() == ErrorCode::kBadPose) << seq.status().toString();
  EXPECT_THAT(seq.status().message(), HasSubstr("trajectory.log line 11"));
}

TEST(RgbdSequenceBroken, Open3dMissingMatrixRow) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  auto lines = readLines(dir.path() / "trajectory.log");
  lines.erase(lines.begin() + 8);
  writeLines(dir.path() / "trajectory.log", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kParse);
  EXPECT_THAT(seq.status().message(), HasSubstr("trajectory.log"));
}

TEST(RgbdSequenceBroken, Open3dGarbageInMatrix) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  auto lines = readLines(dir.path() / "trajectory.log");
  lines[1] = "-0.27 0.02 nan? -0.31";
  writeLines(dir.path() / "trajectory.log", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kParse);
  EXPECT_THAT(seq.status().message(), HasSubstr("trajectory.log line 2"));
  EXPECT_THAT(seq.status().message(), HasSubstr("nan?"));
}

TEST(RgbdSequenceBroken, Open3dFramesOutOfOrder) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  auto lines = readLines(dir.path() / "trajectory.log");
  lines[5] = "7 7 8";
  writeLines(dir.path() / "trajectory.log", lines);
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kParse);
  EXPECT_THAT(seq.status().message(), HasSubstr("line 6"));
}

TEST(RgbdSequenceBroken, Open3dRowMajorIntrinsicMatrix) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  writeText(dir.path() / "camera_primesense.json",
            R"({"width": 640, "height": 480,
                "intrinsic_matrix": [525.0, 0, 319.5, 0, 525.0, 239.5, 0, 0, 1]})");
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(seq.status().message(), HasSubstr("column-major"));
}

TEST(RgbdSequenceBroken, Open3dMissingIntrinsicsFile) {
  ScratchDir dir;
  dir.copyFrom(open3dDir());
  std::filesystem::remove(dir.path() / "camera_primesense.json");
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, dir.path());
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kIo);
  EXPECT_THAT(seq.status().message(), HasSubstr("camera_primesense.json"));
}

TEST(RgbdSequenceBroken, BadDepthScaleOption) {
  RgbdSequenceOptions options;
  options.depth_scale = -5.0;
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir(), options);
  ASSERT_FALSE(seq);
  EXPECT_EQ(seq.status().code(), ErrorCode::kInvalidArgument);
}

TEST(RgbdSequence, DepthScaleOptionScalesDepth) {
  RgbdSequenceOptions options;
  options.depth_scale = 5000.0;
  auto seq = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir(), options);
  ASSERT_TRUE(seq) << seq.status().toString();
  auto reference = RgbdSequence::open(RgbdFormat::kOpen3d, open3dDir());
  ASSERT_TRUE(reference);
  auto a = seq->frame(0);
  auto b = reference->frame(0);
  ASSERT_TRUE(a && b);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < a->depth_m.size(); i += 97) {
    if (b->depth_m[i] == 0.0f) continue;
    EXPECT_NEAR(a->depth_m[i], b->depth_m[i] / 5.0f, 1e-6f);
    ++checked;
  }
  EXPECT_GT(checked, 100u);
}

}  // namespace
}  // namespace divnav::io
