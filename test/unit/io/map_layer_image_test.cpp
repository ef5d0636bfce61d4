#include "divnav/io/map_layer_image.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "io_test_support.hpp"

namespace divnav::io {
namespace {

using test_support::ScratchDir;
using ::testing::HasSubstr;

std::array<std::uint8_t, 3> pixelRgb(const cv::Mat& bgr, int row, int col) {
  const cv::Vec3b p = bgr.at<cv::Vec3b>(row, col);
  return {p[2], p[1], p[0]};
}

TEST(FloatGridTiff, RoundTripsBitExactIncludingSpecialValues) {
  ScratchDir dir;
  const int sx = 7;
  const int sy = 5;
  std::vector<float> values(sx * sy);
  for (int i = 0; i < sx * sy; ++i) values[i] = 0.1f * static_cast<float>(i) - 1.3f;
  values[3] = std::numeric_limits<float>::quiet_NaN();
  values[4] = std::numeric_limits<float>::infinity();
  values[5] = -std::numeric_limits<float>::infinity();
  values[6] = std::numeric_limits<float>::denorm_min();
  values[7] = 3.4e38f;
  values[8] = -0.0f;
  const auto path = dir.path() / "layer.tiff";
  ASSERT_TRUE(writeFloatGridTiff(path, values.data(), sx, sy).isOk());
  auto back = readFloatGridTiff(path);
  ASSERT_TRUE(back) << back.status().toString();
  EXPECT_EQ(back->size_x, sx);
  EXPECT_EQ(back->size_y, sy);
  ASSERT_EQ(back->values.size(), values.size());
  EXPECT_EQ(std::memcmp(back->values.data(), values.data(), values.size() * sizeof(float)), 0);
}

TEST(FloatGridTiff, ImageRowZeroIsLargestIy) {
  ScratchDir dir;
  const int sx = 3;
  const int sy = 4;
  std::vector<float> values(sx * sy);
  for (int iy = 0; iy < sy; ++iy) {
    for (int ix = 0; ix < sx; ++ix) values[iy * sx + ix] = 10.0f * iy + ix;
  }
  const auto path = dir.path() / "layer.tif";
  ASSERT_TRUE(writeFloatGridTiff(path, values.data(), sx, sy).isOk());
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_32FC1);
  ASSERT_EQ(raw.rows, sy);
  ASSERT_EQ(raw.cols, sx);
  EXPECT_EQ(raw.at<float>(0, 0), 30.0f);  // top-left pixel = (ix 0, iy 3)
  EXPECT_EQ(raw.at<float>(0, 2), 32.0f);
  EXPECT_EQ(raw.at<float>(3, 1), 1.0f);  // bottom row = iy 0
}

TEST(FloatGridTiff, RejectsBadArgumentsAndWritesNothing) {
  ScratchDir dir;
  const std::vector<float> v(4, 1.0f);
  EXPECT_EQ(writeFloatGridTiff(dir.path() / "a.tiff", nullptr, 2, 2).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(writeFloatGridTiff(dir.path() / "a.tiff", v.data(), 0, 2).code(),
            ErrorCode::kInvalidArgument);
  const Status ext = writeFloatGridTiff(dir.path() / "a.png", v.data(), 2, 2);
  EXPECT_EQ(ext.code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(ext.message(), HasSubstr(".tif or .tiff"));
  const Status folder = writeFloatGridTiff(dir.path() / "missing" / "a.tiff", v.data(), 2, 2);
  EXPECT_EQ(folder.code(), ErrorCode::kIo);
  EXPECT_THAT(folder.message(), HasSubstr("does not exist"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FloatGridTiff, ReaderRejectsOtherImages) {
  ScratchDir dir;
  const std::vector<std::uint8_t> mask = {0, 1, 1, 0};
  ASSERT_TRUE(writeMaskPng(dir.path() / "m.png", mask.data(), 2, 2).isOk());
  auto r = readFloatGridTiff(dir.path() / "m.png");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kParse);
  EXPECT_EQ(readFloatGridTiff(dir.path() / "none.tiff").status().code(), ErrorCode::kIo);
}

TEST(MaskPng, RoundTripsAndIsFlipped) {
  ScratchDir dir;
  const int sx = 4;
  const int sy = 3;
  std::vector<std::uint8_t> mask(sx * sy, 0);
  mask[0] = 1;           // (0, 0): bottom-left in the image
  mask[2 * sx + 3] = 1;  // (3, 2): top-right
  mask[1 * sx + 1] = 1;
  const auto path = dir.path() / "mask.png";
  ASSERT_TRUE(writeMaskPng(path, mask.data(), sx, sy).isOk());
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_8UC1);
  EXPECT_EQ(raw.at<std::uint8_t>(2, 0), 255);
  EXPECT_EQ(raw.at<std::uint8_t>(0, 3), 255);
  EXPECT_EQ(raw.at<std::uint8_t>(0, 0), 0);
  auto back = readMaskPng(path);
  ASSERT_TRUE(back) << back.status().toString();
  EXPECT_EQ(back->values, mask);
}

TEST(MaskPng, RejectsNonBinaryValuesAndWritesNothing) {
  ScratchDir dir;
  const std::vector<std::uint8_t> mask = {0, 1, 255, 0};
  const auto path = dir.path() / "mask.png";
  const Status s = writeMaskPng(path, mask.data(), 2, 2);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("cell 2"));
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(ColourMap, EndsAreTheDocumentedColours) {
  const auto turbo_lo = colourMapRgb(ColourMap::kTurbo, 0);
  const auto turbo_hi = colourMapRgb(ColourMap::kTurbo, 255);
  EXPECT_GT(turbo_lo[2], turbo_lo[0]);  // low end blue
  EXPECT_GT(turbo_hi[0], turbo_hi[2]);  // high end red
  const auto viridis_lo = colourMapRgb(ColourMap::kViridis, 0);
  const auto viridis_hi = colourMapRgb(ColourMap::kViridis, 255);
  EXPECT_GT(viridis_lo[2], viridis_lo[1]);  // dark purple: blue > green
  EXPECT_LT(viridis_lo[0] + viridis_lo[1] + viridis_lo[2], 300);
  EXPECT_GT(viridis_hi[0], 200);  // yellow: red and green high, blue low
  EXPECT_GT(viridis_hi[1], 200);
  EXPECT_LT(viridis_hi[2], 100);
}

TEST(FalseColourPng, MinMaxScalingUnknownGreyAndFlip) {
  ScratchDir dir;
  // 3 x 2 grid. Row iy = 0: 1, 2, 3; row iy = 1: NaN (valid in mask), 5 (masked out), 1.5.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> values = {1.0f, 2.0f, 3.0f, nan, 5.0f, 1.5f};
  const std::vector<std::uint8_t> valid = {1, 1, 1, 1, 0, 1};
  FalseColourOptions options;
  options.colour_bar = false;
  options.colour_map = ColourMap::kViridis;
  const auto path = dir.path() / "s.png";
  ASSERT_TRUE(writeFalseColourPng(path, values.data(), 3, 2, valid.data(), options).isOk());
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.rows, 2);
  ASSERT_EQ(img.cols, 3);
  const std::array<std::uint8_t, 3> grey = {128, 128, 128};
  // Range [1, 3] (the masked-out 5 does not count). Image row 1 = iy 0.
  EXPECT_EQ(pixelRgb(img, 1, 0), colourMapRgb(ColourMap::kViridis, 0));
  EXPECT_EQ(pixelRgb(img, 1, 1), colourMapRgb(ColourMap::kViridis, 128));  // round(127.5)
  EXPECT_EQ(pixelRgb(img, 1, 2), colourMapRgb(ColourMap::kViridis, 255));
  EXPECT_EQ(pixelRgb(img, 0, 0), grey);                                   // NaN
  EXPECT_EQ(pixelRgb(img, 0, 1), grey);                                   // masked
  EXPECT_EQ(pixelRgb(img, 0, 2), colourMapRgb(ColourMap::kViridis, 64));  // round(63.75)
}

TEST(FalseColourPng, FixedRangeClampsAndNullMaskMeansFinite) {
  ScratchDir dir;
  const std::vector<float> values = {-1.0f, 0.25f, 7.0f, std::numeric_limits<float>::infinity()};
  FalseColourOptions options;
  options.colour_bar = false;
  options.fixed_range = true;
  options.range_min = 0.0f;
  options.range_max = 1.0f;
  options.unknown_rgb = {1, 2, 3};
  const auto path = dir.path() / "f.png";
  ASSERT_TRUE(writeFalseColourPng(path, values.data(), 4, 1, nullptr, options).isOk());
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, 4);
  EXPECT_EQ(pixelRgb(img, 0, 0), colourMapRgb(ColourMap::kTurbo, 0));
  EXPECT_EQ(pixelRgb(img, 0, 1), colourMapRgb(ColourMap::kTurbo, 64));
  EXPECT_EQ(pixelRgb(img, 0, 2), colourMapRgb(ColourMap::kTurbo, 255));
  EXPECT_EQ(pixelRgb(img, 0, 3), (std::array<std::uint8_t, 3>{1, 2, 3}));
}

TEST(FalseColourPng, PixelsPerCellAndColourBarSize) {
  ScratchDir dir;
  std::vector<float> values(5 * 4);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(i);
  FalseColourOptions options;
  options.pixels_per_cell = 3;
  options.colour_bar = false;
  ASSERT_TRUE(writeFalseColourPng(dir.path() / "a.png", values.data(), 5, 4, nullptr, options));
  const cv::Mat a = cv::imread((dir.path() / "a.png").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(a.cols, 15);
  EXPECT_EQ(a.rows, 12);
  // Cell (ix 4, iy 3) = value 19 = the maximum: the 3x3 block at the top right.
  for (int r = 0; r < 3; ++r) {
    for (int c = 12; c < 15; ++c) {
      EXPECT_EQ(pixelRgb(a, r, c), colourMapRgb(ColourMap::kTurbo, 255));
    }
  }
  options.colour_bar = true;
  ASSERT_TRUE(writeFalseColourPng(dir.path() / "b.png", values.data(), 5, 4, nullptr, options));
  const cv::Mat b = cv::imread((dir.path() / "b.png").string(), cv::IMREAD_COLOR);
  EXPECT_GT(b.cols, 15 + 20);
  EXPECT_GE(b.rows, 100);
  EXPECT_EQ(pixelRgb(b, 0, 14), colourMapRgb(ColourMap::kTurbo, 255));
}

TEST(FalseColourPng, RejectsBadOptions) {
  ScratchDir dir;
  const std::vector<float> v(4, 1.0f);
  FalseColourOptions options;
  options.pixels_per_cell = 0;
  EXPECT_EQ(writeFalseColourPng(dir.path() / "x.png", v.data(), 2, 2, nullptr, options).code(),
            ErrorCode::kInvalidArgument);
  options = {};
  options.fixed_range = true;
  options.range_min = 2.0f;
  options.range_max = 1.0f;
  EXPECT_EQ(writeFalseColourPng(dir.path() / "x.png", v.data(), 2, 2, nullptr, options).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(writeFalseColourPng(dir.path() / "x.png", nullptr, 2, 2, nullptr).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FalseColourPng, AllInvalidIsAllGrey) {
  ScratchDir dir;
  const std::vector<float> v(6, 2.0f);
  const std::vector<std::uint8_t> none(6, 0);
  FalseColourOptions options;
  options.colour_bar = false;
  ASSERT_TRUE(writeFalseColourPng(dir.path() / "g.png", v.data(), 3, 2, none.data(), options));
  const cv::Mat img = cv::imread((dir.path() / "g.png").string(), cv::IMREAD_COLOR);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(pixelRgb(img, r, c), (std::array<std::uint8_t, 3>{128, 128, 128}));
  }
}

TEST(GridCrop, BoundingBoxWithMarginAndClipping) {
  const int sx = 10;
  const int sy = 8;
  std::vector<std::uint8_t> mask(sx * sy, 0);
  mask[3 * sx + 2] = 1;
  mask[4 * sx + 5] = 7;
  GridBox box = boundingBoxOfMask(mask.data(), sx, sy, 1);
  EXPECT_EQ(box.x0, 1);
  EXPECT_EQ(box.y0, 2);
  EXPECT_EQ(box.size_x, 6);
  EXPECT_EQ(box.size_y, 4);
  box = boundingBoxOfMask(mask.data(), sx, sy, 0);
  EXPECT_EQ(box.x0, 2);
  EXPECT_EQ(box.size_x, 4);
  EXPECT_EQ(box.size_y, 2);
  box = boundingBoxOfMask(mask.data(), sx, sy, 100);
  EXPECT_EQ(box.x0, 0);
  EXPECT_EQ(box.y0, 0);
  EXPECT_EQ(box.size_x, sx);
  EXPECT_EQ(box.size_y, sy);
  const std::vector<std::uint8_t> empty(sx * sy, 0);
  EXPECT_TRUE(boundingBoxOfMask(empty.data(), sx, sy, 2).empty());
  EXPECT_TRUE(boundingBoxOfMask(nullptr, sx, sy, 2).empty());
  EXPECT_TRUE(boundingBoxOfMask(mask.data(), sx, sy, -1).empty());
}

TEST(GridCrop, CropCopiesTheBoxInGridConvention) {
  const int sx = 5;
  const int sy = 4;
  std::vector<float> values(sx * sy);
  for (int iy = 0; iy < sy; ++iy) {
    for (int ix = 0; ix < sx; ++ix) values[iy * sx + ix] = 100.0f * iy + ix;
  }
  const GridBox box{1, 2, 3, 2};
  auto crop = cropToBoundingBox(values.data(), sx, sy, box);
  ASSERT_TRUE(crop) << crop.status().toString();
  EXPECT_EQ(*crop, (std::vector<float>{201, 202, 203, 301, 302, 303}));
  EXPECT_FALSE(cropToBoundingBox(values.data(), sx, sy, GridBox{3, 0, 3, 1}));
  EXPECT_FALSE(cropToBoundingBox(values.data(), sx, sy, GridBox{-1, 0, 2, 1}));
  EXPECT_FALSE(cropToBoundingBox(values.data(), sx, sy, GridBox{0, 0, 0, 1}));
  const std::vector<std::uint8_t> bytes(sx * sy, 9);
  auto byte_crop = cropToBoundingBox(bytes.data(), sx, sy, box);
  ASSERT_TRUE(byte_crop);
  EXPECT_EQ(byte_crop->size(), 6u);
}

}  // namespace
}  // namespace divnav::io
