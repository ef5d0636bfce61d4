#include "divnav/models/image_preprocess.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace divnav::models {
namespace {

/// Config with scale 1, mean 0, std 1: outputs are the resampled 0-255 values themselves.
ImagePreprocessing raw(int w, int h, ResizeMode mode = ResizeMode::kStretch) {
  ImagePreprocessing p;
  p.input_width_px = w;
  p.input_height_px = h;
  p.resize = mode;
  p.scale = 1.0f;
  return p;
}

/// Image whose R channel is `r` (row-major), G = r + 1, B = r + 2.
std::vector<std::uint8_t> image(const std::vector<int>& r) {
  std::vector<std::uint8_t> rgb;
  for (int v : r) {
    rgb.push_back(static_cast<std::uint8_t>(v));
    rgb.push_back(static_cast<std::uint8_t>(v + 1));
    rgb.push_back(static_cast<std::uint8_t>(v + 2));
  }
  return rgb;
}

TEST(ImagePreprocess, SameSizeIsPlanarCopyInModelChannelOrder) {
  const auto rgb = image({10, 20, 30, 40, 50, 60});  // 3 x 2
  std::vector<float> chw;
  ASSERT_TRUE(preprocessImage({rgb.data(), 3, 2}, raw(3, 2), chw).isOk());
  ASSERT_EQ(chw.size(), 18u);
  // Plane 0 = R (row-major), plane 1 = G, plane 2 = B.
  const std::vector<float> expected = {10, 20, 30, 40, 50, 60, 11, 21, 31,
                                       41, 51, 61, 12, 22, 32, 42, 52, 62};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_FLOAT_EQ(chw[i], expected[i]) << i;

  ImagePreprocessing bgr = raw(3, 2);
  bgr.bgr = true;
  ASSERT_TRUE(preprocessImage({rgb.data(), 3, 2}, bgr, chw).isOk());
  EXPECT_FLOAT_EQ(chw[0], 12.0f);       // plane 0 = B
  EXPECT_FLOAT_EQ(chw[6 + 5], 61.0f);   // plane 1 = G
  EXPECT_FLOAT_EQ(chw[12 + 1], 20.0f);  // plane 2 = R
}

TEST(ImagePreprocess, ScaleMeanStdPerModelChannel) {
  const auto rgb = image({255});  // R 255, G 0 (wraps: 256 -> 0), B 1
  ImagePreprocessing p = raw(1, 1);
  p.scale = 1.0f / 255.0f;
  p.mean = {0.5f, 0.25f, 0.0f};
  p.std = {0.25f, 0.5f, 2.0f};
  std::vector<float> chw;
  ASSERT_TRUE(preprocessImage({rgb.data(), 1, 1}, p, chw).isOk());
  EXPECT_NEAR(chw[0], (1.0 - 0.5) / 0.25, 1e-5);         // 2
  EXPECT_NEAR(chw[1], (0.0 - 0.25) / 0.5, 1e-5);         // -0.5
  EXPECT_NEAR(chw[2], (1.0 / 255.0 - 0.0) / 2.0, 1e-6);  // 0.00196

  // BGR: mean / std are in the model's order, so model channel 0 (B = 1) uses mean[0], std[0].
  p.bgr = true;
  ASSERT_TRUE(preprocessImage({rgb.data(), 1, 1}, p, chw).isOk());
  EXPECT_NEAR(chw[0], (1.0 / 255.0 - 0.5) / 0.25, 1e-5);
  EXPECT_NEAR(chw[2], (1.0 - 0.0) / 2.0, 1e-5);
}

TEST(ImagePreprocess, BilinearUpAndDownWithHalfPixelCentres) {
  // 2 x 1 image, R = 0, 100, stretched to 4 x 1: source x = (x + 0.5) / 2 - 0.5 =
  // -0.25 (clamped to 0), 0.25, 0.75, 1.25 (clamped to 1) -> 0, 25, 75, 100.
  const auto two = image({0, 100});
  std::vector<float> chw;
  ASSERT_TRUE(preprocessImage({two.data(), 2, 1}, raw(4, 1), chw).isOk());
  EXPECT_FLOAT_EQ(chw[0], 0.0f);
  EXPECT_FLOAT_EQ(chw[1], 25.0f);
  EXPECT_FLOAT_EQ(chw[2], 75.0f);
  EXPECT_FLOAT_EQ(chw[3], 100.0f);
  // 4 x 2 image to 2 x 1: source x = (x + 0.5) * 2 - 0.5 = 0.5, 2.5; y = 0.5: mean of 2 x 2.
  const auto four = image({0, 10, 20, 30, 40, 50, 60, 70});
  ASSERT_TRUE(preprocessImage({four.data(), 4, 2}, raw(2, 1), chw).isOk());
  ASSERT_EQ(chw.size(), 6u);
  EXPECT_FLOAT_EQ(chw[0], (0 + 10 + 40 + 50) / 4.0f);
  EXPECT_FLOAT_EQ(chw[1], (20 + 30 + 60 + 70) / 4.0f);
  EXPECT_FLOAT_EQ(chw[2], (1 + 11 + 41 + 51) / 4.0f);  // G plane
}

TEST(ImagePreprocess, LetterboxPadsCentredAndReportsTheTransform) {
  // 8 x 4 image into 4 x 4: scale 0.5, scaled 4 x 2, one row of padding above and below.
  std::vector<int> r;
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 8; ++u) r.push_back(v * 8 + u);
  const auto rgb = image(r);
  ImagePreprocessing p = raw(4, 4, ResizeMode::kLetterbox);
  p.pad_value = 114;
  std::vector<float> chw;
  InputTransform t;
  ASSERT_TRUE(preprocessImage({rgb.data(), 8, 4}, p, chw, &t).isOk());
  EXPECT_FLOAT_EQ(t.scale_x, 0.5f);
  EXPECT_FLOAT_EQ(t.scale_y, 0.5f);
  EXPECT_FLOAT_EQ(t.pad_x_px, 0.0f);
  EXPECT_FLOAT_EQ(t.pad_y_px, 1.0f);
  for (int x = 0; x < 4; ++x) {
    EXPECT_FLOAT_EQ(chw[x], 114.0f);       // row 0: padding
    EXPECT_FLOAT_EQ(chw[12 + x], 114.0f);  // row 3: padding
    EXPECT_FLOAT_EQ(chw[16 + x], 114.0f);  // G plane, row 0
    // Row 1 = scaled row 0 = mean of image rows 0, 1 and columns 2x, 2x + 1.
    const float expected = (r[2 * x] + r[2 * x + 1] + r[8 + 2 * x] + r[8 + 2 * x + 1]) / 4.0f;
    EXPECT_FLOAT_EQ(chw[4 + x], expected) << x;
  }
  // A point maps back: input (x, y) -> image ((x - pad) / scale).
  EXPECT_FLOAT_EQ((2.0f - t.pad_y_px) / t.scale_y, 2.0f);  // input row edge 2 = image row edge 2

  // Taller than wide: 2 x 6 into 4 x 4: scale min(2, 2/3) = 2/3 -> 1.33 -> round 1 x 4, pad x 1.
  const auto tall = image({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  ASSERT_TRUE(preprocessImage({tall.data(), 2, 6}, p, chw, &t).isOk());
  EXPECT_FLOAT_EQ(t.pad_x_px, 1.0f);
  EXPECT_FLOAT_EQ(t.pad_y_px, 0.0f);
  EXPECT_FLOAT_EQ(t.scale_x, 0.5f);
  EXPECT_FLOAT_EQ(t.scale_y, 4.0f / 6.0f);
  EXPECT_FLOAT_EQ(chw[0], 114.0f);
  EXPECT_FLOAT_EQ(chw[2], 114.0f);
  EXPECT_FLOAT_EQ(chw[3], 114.0f);
}

TEST(ImagePreprocess, CenterCropCutsTheOverhangEqually) {
  // 4 x 2 into 2 x 2: scale max(0.5, 1) = 1, scaled 4 x 2, columns 1 and 2 kept.
  const auto rgb = image({0, 10, 20, 30, 40, 50, 60, 70});
  std::vector<float> chw;
  InputTransform t;
  ASSERT_TRUE(
      preprocessImage({rgb.data(), 4, 2}, raw(2, 2, ResizeMode::kCenterCrop), chw, &t).isOk());
  EXPECT_FLOAT_EQ(chw[0], 10.0f);
  EXPECT_FLOAT_EQ(chw[1], 20.0f);
  EXPECT_FLOAT_EQ(chw[2], 50.0f);
  EXPECT_FLOAT_EQ(chw[3], 60.0f);
  EXPECT_FLOAT_EQ(t.pad_x_px, -1.0f);
  EXPECT_FLOAT_EQ(t.pad_y_px, 0.0f);
  EXPECT_FLOAT_EQ(t.scale_x, 1.0f);
}

TEST(ImagePreprocess, BadInputIsRefusedAndChangesNothing) {
  const auto rgb = image({1, 2, 3, 4});
  std::vector<float> chw(5, -7.0f);
  EXPECT_EQ(preprocessImage({nullptr, 2, 2}, raw(2, 2), chw).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(preprocessImage({rgb.data(), 0, 2}, raw(2, 2), chw).code(),
            ErrorCode::kInvalidArgument);
  ImagePreprocessing p = raw(2, 2);
  p.std = {1.0f, 0.0f, 1.0f};
  const Status s = preprocessImage({rgb.data(), 2, 2}, p, chw);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(s.message().find("std"), std::string::npos) << s.message();
  EXPECT_EQ(preprocessImage({rgb.data(), 2, 2}, raw(0, 2), chw).code(),
            ErrorCode::kInvalidArgument);
  p = raw(2, 2);
  p.pad_value = 256;
  EXPECT_FALSE(p.validate().isOk());
  p = raw(ImagePreprocessing::kMaxInputSidePx + 1, 2);
  EXPECT_FALSE(p.validate().isOk());
  ASSERT_EQ(chw.size(), 5u);
  for (float v : chw) EXPECT_EQ(v, -7.0f);
}

TEST(ImagePreprocess, ReusesTheBuffer) {
  const auto rgb = image({1, 2, 3, 4});
  std::vector<float> chw;
  ASSERT_TRUE(preprocessImage({rgb.data(), 2, 2}, raw(4, 4), chw).isOk());
  const float* before = chw.data();
  ASSERT_TRUE(preprocessImage({rgb.data(), 2, 2}, raw(4, 4), chw).isOk());
  EXPECT_EQ(chw.data(), before);
}

TEST(ImagePreprocess, ResizeModeNames) {
  for (ResizeMode m : {ResizeMode::kStretch, ResizeMode::kLetterbox, ResizeMode::kCenterCrop}) {
    auto parsed = parseResizeMode(toString(m));
    ASSERT_TRUE(parsed.hasValue());
    EXPECT_EQ(*parsed, m);
  }
  EXPECT_EQ(parseResizeMode("crop").status().code(), ErrorCode::kParse);
}

}  // namespace
}  // namespace divnav::models
