// Raw YOLO head decode + NMS (issue 18): hand-worked head outputs, and random heads against a
// plain reference written here independently (double precision, logical tensors packed into the
// model layouts by the test's own code).
#include "divnav/models/yolo_decode.hpp"
#include "divnav/models/yolo_detector_base.hpp"

#include <gtest/gtest.h>

#include "detector_test_support.hpp"
#include "yolo_reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace divnav::models {
namespace {

using namespace yolo_reference;
using detector_test::yoloConfig;

YoloTensorView view(const std::vector<float>& data, std::vector<std::int64_t> dims) {
  YoloTensorView v;
  v.data = data.data();
  v.rank = static_cast<int>(dims.size());
  for (std::size_t i = 0; i < dims.size(); ++i) v.dims[i] = dims[i];
  return v;
}

void expectSame(const std::vector<YoloBox>& got, const std::vector<RefBox>& want, double box_tol) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("detection " + std::to_string(i));
    EXPECT_EQ(got[i].class_index, want[i].cls);
    EXPECT_EQ(got[i].anchor, want[i].anchor);
    EXPECT_NEAR(got[i].score, want[i].score, 1e-6);
    EXPECT_NEAR(got[i].x_min, want[i].x0, box_tol);
    EXPECT_NEAR(got[i].y_min, want[i].y0, box_tol);
    EXPECT_NEAR(got[i].x_max, want[i].x1, box_tol);
    EXPECT_NEAR(got[i].y_max, want[i].y1, box_tol);
  }
}

// The box's corners.
void expectCorners(const YoloBox& b, float x_min, float y_min, float x_max, float y_max) {
  EXPECT_FLOAT_EQ(b.x_min, x_min);
  EXPECT_FLOAT_EQ(b.y_min, y_min);
  EXPECT_FLOAT_EQ(b.x_max, x_max);
  EXPECT_FLOAT_EQ(b.y_max, y_max);
}

// ---------------------------------------------------------------------------------------------
// Hand-worked YOLOv8 head: input 16x16, strides 8 and 16 (2x2 + 1x1 = 5 anchors), reg_max 4,
// 2 classes: 18 channels.

YoloDecodeConfig v8Small() {
  YoloDecodeConfig c = yoloConfig(YoloHead::kYoloV8, 2, 16, 16, {8, 16}, 0.25f, 0.5f);
  c.reg_max = 4;
  return c;
}

// logical[a][ch], every class logit -20 (sigmoid 2e-9) and every DFL bin -1000 (exp underflows
// to exactly 0 beside a bin at 0).
std::vector<std::vector<double>> v8Blank() {
  auto logical = std::vector<std::vector<double>>(5, std::vector<double>(18, -1000.0));
  for (auto& a : logical) a[16] = a[17] = -20.0;
  return logical;
}

TEST(YoloDecode, V8SingleAnchorDflWorkedByHand) {
  auto logical = v8Blank();
  // Anchor 3 = level 0, cell (x 1, y 1): centre (1.5, 1.5) cells. Class 1 logit 0: score 0.5.
  auto& v = logical[3];
  v[17] = 0.0;
  v[0 * 4 + 2] = 0.0;                          // l: all mass on bin 2 -> 2
  v[1 * 4 + 1] = v[1 * 4 + 2] = 0.0;           // t: bins 1 and 2 equal -> 1.5
  for (int j = 0; j < 4; ++j) v[8 + j] = 3.0;  // r: uniform over 0..3 -> 1.5
  v[3 * 4 + 0] = 0.0;                          // b: bin 0 -> 0
  const std::vector<float> t = packV8Concat(logical);
  auto dec = YoloDecoder::create(v8Small());
  ASSERT_TRUE(dec.hasValue()) << dec.status().toString();
  EXPECT_EQ(dec->outputCount(), 1);
  EXPECT_EQ(dec->expectedShape(0), "1x18x5");
  const YoloTensorView outs[] = {view(t, {1, 18, 5})};
  std::vector<YoloBox> out;
  // Input pixels: ((1.5 - 2) 8, (1.5 - 1.5) 8, (1.5 + 1.5) 8, (1.5 + 0) 8) = (-4, 0, 24, 12).
  // Image 32x32 at scale 2 (input = image * 0.5): (-8, 0, 48, 24) clipped to (0, 0, 32, 24).
  ASSERT_TRUE(dec->decode(outs, {}, {0.5f, 0.5f, 0.0f, 0.0f}, 32, 32, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].class_index, 1);
  EXPECT_EQ(out[0].anchor, 3);
  EXPECT_FLOAT_EQ(out[0].score, 0.5f);
  expectCorners(out[0], 0.0f, 0.0f, 32.0f, 24.0f);
  // With padding: input = image * 1 + (4, 2): image = (-8, -2, 20, 10) -> (0, 0, 20, 10).
  ASSERT_TRUE(dec->decode(outs, {}, {1.0f, 1.0f, 4.0f, 2.0f}, 40, 40, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].x_max, 20.0f);
  EXPECT_FLOAT_EQ(out[0].y_max, 10.0f);
  const PixelBox pb = toPixelBox(out[0]);
  EXPECT_EQ(pb.x_min_px, 0);
  EXPECT_EQ(pb.x_max_px, 20);
  EXPECT_EQ(pb.y_max_px, 10);

  // Class 1 not wanted: class 0 (score 2e-9) is below the threshold: nothing.
  const std::vector<std::uint8_t> only0{1, 0};
  ASSERT_TRUE(dec->decode(outs, only0, {}, 16, 16, out).isOk());
  EXPECT_TRUE(out.empty());
}

TEST(YoloDecode, V8PerLevelOutputsAndTheCoarseLevel) {
  auto logical = v8Blank();
  // Anchor 4 = level 1 (stride 16), cell (0, 0): centre (0.5, 0.5) cells = (8, 8) px.
  // Every side on bin 1 -> distances 1 cell = 16 px: box (-8, -8, 24, 24) -> clip (0, 0, 16, 16).
  auto& v = logical[4];
  for (int side = 0; side < 4; ++side) v[side * 4 + 1] = 0.0;
  v[16] = 2.0;  // class 0, sigmoid(2)
  YoloDecodeConfig c = v8Small();
  c.concatenated = false;
  auto dec = YoloDecoder::create(c);
  ASSERT_TRUE(dec.hasValue());
  ASSERT_EQ(dec->outputCount(), 2);
  EXPECT_EQ(dec->expectedShape(0), "1x18x2x2");
  EXPECT_EQ(dec->expectedShape(1), "1x18x1x1");
  const auto lv = packV8Levels(logical, c);
  const YoloTensorView outs[] = {view(lv[0], {1, 18, 2, 2}), view(lv[1], {1, 18, 1, 1})};
  std::vector<YoloBox> out;
  ASSERT_TRUE(dec->decode(outs, {}, {}, 16, 16, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].anchor, 4);
  EXPECT_EQ(out[0].class_index, 0);
  EXPECT_FLOAT_EQ(out[0].score, float(1.0 / (1.0 + std::exp(-2.0))));
  EXPECT_FLOAT_EQ(out[0].x_min, 0.0f);
  EXPECT_FLOAT_EQ(out[0].x_max, 16.0f);
  // Unclipped on a bigger image: (-8, -8, 24, 24) -> (0, 0, 24, 24).
  ASSERT_TRUE(dec->decode(outs, {}, {}, 100, 100, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].x_max, 24.0f);
  EXPECT_FLOAT_EQ(out[0].y_max, 24.0f);
}

TEST(YoloDecode, V8WithoutDflTakesTheDistancesAsGiven) {
  // reg_max 1 (heads without DFL): channels l t r b cls; one level, stride 8, input 16x8 (2x1).
  YoloDecodeConfig c = v8Small();
  c.reg_max = 1;
  c.num_classes = 1;
  c.input_height_px = 8;
  c.strides = {8};
  // logical[a][ch]: cell 1 (centre 1.5 cells) distances 0.5, 0.25, 1, 0.5 -> box
  // ((1.5 - 0.5) 8, (0.5 - 0.25) 8, (1.5 + 1) 8, (0.5 + 0.5) 8) = (8, 2, 20, 8) -> x clipped to 16.
  const std::vector<std::vector<double>> logical{{1, 1, 1, 1, -20.0}, {0.5, 0.25, 1, 0.5, 3.0}};
  const std::vector<float> t = packV8Concat(logical);
  auto dec = YoloDecoder::create(c);
  ASSERT_TRUE(dec.hasValue()) << dec.status().toString();
  const YoloTensorView outs[] = {view(t, {1, 5, 2})};
  std::vector<YoloBox> out;
  ASSERT_TRUE(dec->decode(outs, {}, {}, 16, 8, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].anchor, 1);
  expectCorners(out[0], 8.0f, 2.0f, 16.0f, 8.0f);
}

// ---------------------------------------------------------------------------------------------
// Hand-worked YOLOv7 head, probabilities (exact binary fractions): input 16x8, stride 8 (grid
// 2x1), one anchor 12x10, 2 classes; fields x y w h obj c0 c1.

YoloDecodeConfig v7Small() {
  YoloDecodeConfig c = yoloConfig(YoloHead::kYoloV7, 2, 16, 8, {8}, 0.25f, 0.5f);
  c.anchors = {{{12.0f, 10.0f}}};
  c.logits = false;
  return c;
}

// level[anchor][y][x][field]
using V7Level = std::vector<std::vector<std::vector<std::vector<double>>>>;

// The v7Small() level (one anchor, grid 2x1) with the fields of its two cells.
V7Level v7Cells(std::vector<double> cell0, std::vector<double> cell1) {
  V7Level l(1,
            std::vector<std::vector<std::vector<double>>>(1, std::vector<std::vector<double>>(2)));
  l[0][0][0] = std::move(cell0);
  l[0][0][1] = std::move(cell1);
  return l;
}

// Decodes `l` as v7Small()'s one output (channels first, 1x7x1x2) onto the whole 16x8 input.
Status decodeV7Small(YoloDecoder& dec, const V7Level& l, std::vector<YoloBox>& out) {
  const std::vector<float> t = packV7(l, false);
  const YoloTensorView outs[] = {view(t, {1, 7, 1, 2})};
  return dec.decode(outs, {}, {}, 16, 8, out);
}

// Cell 0: px 0.625 -> cx (1.25 - 0.5 + 0) 8 = 6; cell 1: px 0.375 -> (0.75 - 0.5 + 1) 8 = 10.
// py 0.5625 -> cy 5; w, h 0.5 -> (2 0.5)^2 anchor = 12 x 10. Boxes [0, 12] and [4, 16] x [0, 10]:
// intersection 80, union 160, IoU exactly 0.5.
V7Level v7HalfOverlap(double score0, double score1) {
  return v7Cells({0.625, 0.5625, 0.5, 0.5, 1.0, score0, 0.0},
                 {0.375, 0.5625, 0.5, 0.5, 1.0, score1, 0.0});
}

TEST(YoloDecode, V7BoxesWorkedByHandAndNmsAtTheIouThreshold) {
  const V7Level l = v7HalfOverlap(0.875, 0.75);
  std::vector<YoloBox> out;
  {
    auto dec = YoloDecoder::create(v7Small());  // nms_iou 0.5: IoU 0.5 is not > 0.5: both kept
    ASSERT_TRUE(dec.hasValue()) << dec.status().toString();
    EXPECT_EQ(dec->expectedShape(0), "1x7x1x2");
    ASSERT_TRUE(decodeV7Small(*dec, l, out).isOk());
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].anchor, 0);
    EXPECT_FLOAT_EQ(out[0].score, 0.875f);
    expectCorners(out[0], 0.0f, 0.0f, 12.0f, 8.0f);  // y_max 10 clipped to the 8-pixel image
    EXPECT_EQ(out[1].anchor, 1);
    EXPECT_FLOAT_EQ(out[1].score, 0.75f);
    EXPECT_FLOAT_EQ(out[1].x_min, 4.0f);
    EXPECT_FLOAT_EQ(out[1].x_max, 16.0f);
    EXPECT_FLOAT_EQ(boxIou(YoloBox{0, 1, 0, 0, 12, 10, 0}, YoloBox{0, 1, 4, 0, 16, 10, 1}), 0.5f);
  }
  {
    YoloDecodeConfig c = v7Small();
    c.nms_iou = 0.49f;  // IoU 0.5 > 0.49: the lower score is suppressed
    auto dec = YoloDecoder::create(c);
    ASSERT_TRUE(decodeV7Small(*dec, l, out).isOk());
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].anchor, 0);
  }
  {
    // Different classes never suppress each other.
    V7Level l2 = v7HalfOverlap(0.875, 0.0);
    l2[0][0][1][6] = 0.75;
    YoloDecodeConfig c = v7Small();
    c.nms_iou = 0.0f;
    auto dec = YoloDecoder::create(c);
    ASSERT_TRUE(decodeV7Small(*dec, l2, out).isOk());
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].class_index, 0);
    EXPECT_EQ(out[1].class_index, 1);
  }
}

TEST(YoloDecode, ScoreThresholdIsInclusiveAndObjTimesClass) {
  // obj 0.5 * cls 0.5 = 0.25 exactly: kept at threshold 0.25, dropped at 0.2500001.
  V7Level l = v7HalfOverlap(0.5, 0.0);
  l[0][0][0][4] = 0.5;
  std::vector<YoloBox> out;
  auto dec = YoloDecoder::create(v7Small());
  ASSERT_TRUE(decodeV7Small(*dec, l, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out[0].score, 0.25f);
  YoloDecodeConfig c = v7Small();
  c.score_threshold = std::nextafter(0.25f, 1.0f);
  auto dec2 = YoloDecoder::create(c);
  ASSERT_TRUE(decodeV7Small(*dec2, l, out).isOk());
  EXPECT_TRUE(out.empty());
}

TEST(YoloDecode, TiesAreBrokenByAnchorThenClass) {
  // Cell 0 px 0.75 -> cx (1.5 - 0.5 + 0) 8 = 8; cell 1 px 0.25 -> (0.5 - 0.5 + 1) 8 = 8: the same
  // box, the same score 0.75: the lower anchor (0) is kept, whichever cell holds what.
  V7Level l = v7Cells({0.75, 0.5, 0.5, 0.5, 1.0, 0.75, 0.0}, {0.25, 0.5, 0.5, 0.5, 1.0, 0.75, 0.0});
  std::vector<YoloBox> out;
  auto dec = YoloDecoder::create(v7Small());
  {
    ASSERT_TRUE(decodeV7Small(*dec, l, out).isOk());
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].anchor, 0);
    EXPECT_FLOAT_EQ(out[0].x_min, 2.0f);
    EXPECT_FLOAT_EQ(out[0].x_max, 14.0f);
  }
  {
    std::swap(l[0][0][0], l[0][0][1]);  // now cell 0 has px 0.25: cx 0; cell 1 px 0.75: cx 16
    l[0][0][0][0] = 0.75 - 0.5;         // cx (0.5 - 0.5 + 0) 8 = 0
    l[0][0][1][0] = 0.25 + 0.5;         // cx (1.5 - 0.5 + 1) 8 = 16: disjoint, both kept
    ASSERT_TRUE(decodeV7Small(*dec, l, out).isOk());
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].anchor, 0);  // equal scores: the output order follows the anchor
    EXPECT_EQ(out[1].anchor, 1);
  }
  {
    // Equal scores and classes 1 and 0 on one cell each: class 0 first.
    V7Level m = v7HalfOverlap(0.0, 0.75);
    m[0][0][0][6] = 0.75;  // cell 0: class 1 at 0.75; cell 1: class 0 at 0.75
    ASSERT_TRUE(decodeV7Small(*dec, m, out).isOk());
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].class_index, 0);
    EXPECT_EQ(out[0].anchor, 1);
    EXPECT_EQ(out[1].class_index, 1);
    EXPECT_EQ(out[1].anchor, 0);
  }
  {
    // One anchor with equal class scores: the lower class index is its candidate.
    V7Level m = v7HalfOverlap(0.5, 0.0);
    m[0][0][0][6] = 0.5;
    ASSERT_TRUE(decodeV7Small(*dec, m, out).isOk());
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].class_index, 0);
  }
}

TEST(YoloDecode, MaxDetectionsKeepsTheBest) {
  V7Level l = v7HalfOverlap(0.5, 0.875);
  YoloDecodeConfig c = v7Small();
  c.max_detections = 1;
  auto dec = YoloDecoder::create(c);
  std::vector<YoloBox> out;
  ASSERT_TRUE(decodeV7Small(*dec, l, out).isOk());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].anchor, 1);
  EXPECT_FLOAT_EQ(out[0].score, 0.875f);
}

TEST(YoloDecode, BadOutputsAreErrorsWithNothingWritten) {
  auto dec = YoloDecoder::create(v7Small());
  ASSERT_TRUE(dec.hasValue());
  const V7Level l = v7HalfOverlap(0.875, 0.75);
  std::vector<float> t = packV7(l, false);
  std::vector<YoloBox> out(3);
  {
    std::vector<float> bad = t;
    bad[5] = std::numeric_limits<float>::quiet_NaN();
    const YoloTensorView outs[] = {view(bad, {1, 7, 1, 2})};
    const Status s = dec->decode(outs, {}, {}, 16, 8, out);
    EXPECT_EQ(s.code(), ErrorCode::kNonFinite);
    EXPECT_NE(s.message().find("NaN"), std::string::npos) << s.message();
    EXPECT_TRUE(out.empty());
    bad[5] = std::numeric_limits<float>::infinity();
    EXPECT_EQ(dec->decode(outs, {}, {}, 16, 8, out).code(), ErrorCode::kNonFinite);
  }
  {
    const YoloTensorView outs[] = {view(t, {1, 7, 2, 1})};  // H and W swapped
    const Status s = dec->decode(outs, {}, {}, 16, 8, out);
    EXPECT_EQ(s.code(), ErrorCode::kSizeMismatch);
    EXPECT_NE(s.message().find("1x7x2x1"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("1x7x1x2"), std::string::npos) << s.message();
  }
  {
    const YoloTensorView outs[] = {view(t, {1, 14})};
    EXPECT_EQ(dec->decode(outs, {}, {}, 16, 8, out).code(), ErrorCode::kSizeMismatch);
    const YoloTensorView two[] = {view(t, {1, 7, 1, 2}), view(t, {1, 7, 1, 2})};
    EXPECT_EQ(dec->decode(two, {}, {}, 16, 8, out).code(), ErrorCode::kSizeMismatch);
    EXPECT_EQ(dec->decode({}, {}, {}, 16, 8, out).code(), ErrorCode::kSizeMismatch);
  }
  const YoloTensorView good[] = {view(t, {1, 7, 1, 2})};
  const std::vector<std::uint8_t> mask3{1, 1, 1};
  EXPECT_EQ(dec->decode(good, mask3, {}, 16, 8, out).code(), ErrorCode::kSizeMismatch);
  EXPECT_EQ(dec->decode(good, {}, {}, 0, 8, out).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(dec->decode(good, {}, {0.0f, 1.0f, 0.0f, 0.0f}, 16, 8, out).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_TRUE(out.empty());
  ASSERT_TRUE(dec->decode(good, {}, {}, 16, 8, out).isOk());
  EXPECT_EQ(out.size(), 2u);
}

TEST(YoloDecode, ConfigValidation) {
  const auto code = [](const YoloDecodeConfig& c) {
    return YoloDecoder::create(c).status().code();
  };
  EXPECT_EQ(code(v8Small()), ErrorCode::kOk);
  EXPECT_EQ(code(v7Small()), ErrorCode::kOk);
  YoloDecodeConfig c = v8Small();
  c.num_classes = 0;
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v8Small();
  c.strides = {8, 24};  // 24 does not divide 16
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v8Small();
  c.reg_max = 0;
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v8Small();
  c.nms_iou = 1.5f;
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v8Small();
  c.score_threshold = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v8Small();
  c.max_detections = 0;
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v7Small();
  c.anchors.clear();
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v7Small();
  c.anchors = {{{12.0f, -1.0f}}};
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
  c = v7Small();
  c.strides = {8, 8};
  c.anchors = {{{1.0f, 1.0f}}, {{1.0f, 1.0f}, {2.0f, 2.0f}}};  // unequal counts
  EXPECT_EQ(code(c), ErrorCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Random heads against the reference.

TEST(YoloDecode, RandomV8HeadsMatchTheReference) {
  std::mt19937 rng(18);
  std::normal_distribution<double> n01(0.0, 1.0);
  YoloDecodeConfig c = yoloConfig(YoloHead::kYoloV8, 5, 64, 32, {8, 16, 32}, 0.3f, 0.45f);
  c.reg_max = 8;
  c.max_detections = 40;
  const int anchors = 8 * 4 + 4 * 2 + 2 * 1, channels = 4 * 8 + 5;
  std::vector<std::vector<double>> logical(anchors, std::vector<double>(channels));
  for (auto& a : logical)
    for (int ch = 0; ch < channels; ++ch) a[ch] = ch < 32 ? 2.0 * n01(rng) : n01(rng) - 0.8;
  const InputTransform t{0.5f, 0.5f, 0.0f, 4.0f};  // a 128x48 image letterboxed into 64x32
  for (const bool concat : {true, false}) {
    for (const bool all : {true, false}) {
      SCOPED_TRACE(std::string(concat ? "concatenated" : "per level") + (all ? ", all" : ", mask"));
      c.concatenated = concat;
      const std::vector<std::uint8_t> mask =
          all ? std::vector<std::uint8_t>{} : std::vector<std::uint8_t>{0, 1, 0, 1, 1};
      auto dec = YoloDecoder::create(c);
      ASSERT_TRUE(dec.hasValue());
      std::vector<YoloBox> out;
      std::vector<float> cat;
      std::vector<std::vector<float>> lv;
      std::vector<YoloTensorView> outs;
      if (concat) {
        cat = packV8Concat(logical);
        outs.push_back(view(cat, {1, channels, anchors}));
      } else {
        lv = packV8Levels(logical, c);
        outs.push_back(view(lv[0], {1, channels, 4, 8}));
        outs.push_back(view(lv[1], {1, channels, 2, 4}));
        outs.push_back(view(lv[2], {1, channels, 1, 2}));
      }
      ASSERT_TRUE(dec->decode(outs, mask, t, 128, 48, out).isOk());
      const auto want = refDecodeV8(logical, c, mask, t, 128, 48);
      EXPECT_GT(want.size(), 5u);  // the data exercises NMS, not an empty list
      expectSame(out, want, 1e-3);
    }
  }
}

TEST(YoloDecode, RandomV7HeadsMatchTheReferenceInBothLayouts) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  YoloDecodeConfig c = yoloConfig(YoloHead::kYoloV7, 3, 32, 64, {8, 16}, 0.2f, 0.5f);
  c.anchors = {{{10, 13}, {16, 30}, {33, 23}}, {{30, 61}, {62, 45}, {59, 119}}};
  V7Logical logical(2);
  for (int l = 0; l < 2; ++l) {
    const int gh = 64 / c.strides[l], gw = 32 / c.strides[l];
    logical[l].assign(3, std::vector<std::vector<std::vector<double>>>(
                             gh, std::vector<std::vector<double>>(gw, std::vector<double>(8))));
    for (auto& a : logical[l])
      for (auto& row : a)
        for (auto& cell : row)
          for (auto& f : cell) f = n01(rng);
  }
  const InputTransform t{1.0f, 1.0f, 0.0f, 0.0f};
  for (const bool last : {false, true}) {
    SCOPED_TRACE(last ? "channels last" : "channels first");
    c.layout = last ? YoloV7Layout::kChannelsLast : YoloV7Layout::kChannelsFirst;
    auto dec = YoloDecoder::create(c);
    ASSERT_TRUE(dec.hasValue());
    const std::vector<float> t0 = packV7(logical[0], last), t1 = packV7(logical[1], last);
    std::vector<YoloTensorView> outs;
    if (last) {
      outs = {view(t0, {1, 3, 8, 4, 8}), view(t1, {1, 3, 4, 2, 8})};
    } else {
      outs = {view(t0, {1, 24, 8, 4}), view(t1, {1, 24, 4, 2})};
    }
    std::vector<YoloBox> out;
    ASSERT_TRUE(dec->decode(outs, {}, t, 32, 64, out).isOk());
    const auto want = refDecodeV7(logical, c, {}, t, 32, 64);
    EXPECT_GT(want.size(), 5u);
    expectSame(out, want, 1e-3);
  }
}

// ---------------------------------------------------------------------------------------------

TEST(YoloClassNames, ReadAndMatch) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("divnav_yolo_names_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.names").string();
  std::ofstream(good) << "person\n  Chair \r\ndining table\n";
  auto names = readClassNames(good);
  ASSERT_TRUE(names.hasValue()) << names.status().toString();
  EXPECT_EQ(*names, (std::vector<std::string>{"person", "Chair", "dining table"}));
  const std::string gap = (dir / "gap.names").string();
  std::ofstream(gap) << "person\n\nchair\n";
  EXPECT_EQ(readClassNames(gap).status().code(), ErrorCode::kParse);
  EXPECT_EQ(readClassNames((dir / "missing.names").string()).status().code(), ErrorCode::kIo);
  std::filesystem::remove_all(dir);

  YoloClassMatcher m(*names);
  m.update({"chair", "sofa", "Dining Table ", "CHAIR"});
  EXPECT_EQ(std::vector<std::uint8_t>(m.mask().begin(), m.mask().end()),
            (std::vector<std::uint8_t>{0, 1, 1}));
  EXPECT_EQ(m.label(1), "chair");  // the first asked text that matched
  EXPECT_EQ(m.label(2), "Dining Table ");
  EXPECT_EQ(m.unknownInCurrent(), 1);
  m.update({"chair", "sofa", "Dining Table ", "CHAIR"});  // unchanged: not counted again
  EXPECT_EQ(m.unknownRequests(), 1u);
  m.update({"sofa", "bed"});
  EXPECT_EQ(m.unknownInCurrent(), 2);
  EXPECT_EQ(m.unknownRequests(), 3u);
  EXPECT_EQ(std::vector<std::uint8_t>(m.mask().begin(), m.mask().end()),
            (std::vector<std::uint8_t>{0, 0, 0}));
}

}  // namespace
}  // namespace divnav::models
