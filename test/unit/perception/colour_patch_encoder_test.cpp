#include "divnav/perception/colour_patch_encoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace divnav {
namespace {

double dot(const float* a, const float* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += double(a[i]) * b[i];
  return s;
}

TEST(ColourPatchEncoder, UnitDeterministicAndColourSensitive) {
  // Left half red, right half blue.
  const int w = 64, h = 32;
  std::vector<std::uint8_t> rgb(w * h * 3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      std::uint8_t* p = &rgb[(v * w + u) * 3];
      p[0] = u < 32 ? 220 : 10;
      p[1] = 20;
      p[2] = u < 32 ? 10 : 230;
    }
  ColourPatchEncoder enc(4, 8, 32);
  PatchGrid a, b;
  ASSERT_TRUE(enc.encode({{rgb.data(), w, h}, {}}, a).isOk());
  ASSERT_TRUE(enc.encode({{rgb.data(), w, h}, {}}, b).isOk());
  EXPECT_EQ(a.data, b.data);
  ASSERT_EQ(a.grid_rows, 4);
  ASSERT_EQ(a.grid_cols, 8);
  ASSERT_TRUE(a.view().validate().isOk());
  for (std::size_t p = 0; p < a.view().patchCount(); ++p) {
    EXPECT_NEAR(dot(a.view().patch(p), a.view().patch(p), 32), 1.0, 1e-5);
  }
  const float* red0 = a.view().patch(0);
  const float* red1 = a.view().patch(1);
  const float* blue = a.view().patch(7);
  EXPECT_NEAR(dot(red0, red1, 32), 1.0, 1e-5);
  EXPECT_LT(dot(red0, blue, 32), 0.9);
}

TEST(ColourPatchEncoder, RejectsTinyOrEmptyImages) {
  ColourPatchEncoder enc(24, 24, 16);
  PatchGrid out;
  std::vector<std::uint8_t> rgb(10 * 10 * 3, 0);
  EXPECT_EQ(enc.encode({{rgb.data(), 10, 10}, {}}, out).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(enc.encode({}, out).code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav
