// The OpenCV DNN YOLO detector (issue 18) on tiny raw-head ONNX graphs that make_yolo_onnx.py
// writes at test time: the heads are computed here in plain loops from the same weight formula,
// decoded with the test's reference (yolo_reference.hpp) and compared with the detector's
// detections; card and model errors give a clear Status, never a crash.
#include "divnav/models/opencv_yolo_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/dnn.hpp>
#include <string>
#include <utility>
#include <vector>

#include "detector_test_support.hpp"
#include "divnav/models/model_loader.hpp"
#include "yolo_reference.hpp"

namespace divnav::models {
namespace {

using namespace yolo_reference;
using detector_test::appendV8Level;
using detector_test::v7Level;

constexpr int kSize = 64;  // the graphs' input

// The weight formula of make_yolo_onnx.py.
double weight(int level, int o, int i, int ky, int kx) {
  return static_cast<float>(0.05 *
                            std::sin(1 + 0.7 * o + 1.3 * i + 0.37 * ky + 0.11 * kx + 0.5 * level));
}
double bias(int level, int o, bool score_channel) {
  return static_cast<float>(0.1 * std::cos(o + level) + (score_channel ? -0.5 : 0.0));
}

// One level's Conv (kernel = stride = s, 3 -> channels) on the 1x3xkSizexkSize input: [o][y][x].
detector_test::ConvOutput conv(const std::vector<float>& chw, int level, int s, int channels,
                               bool (*score_channel)(int)) {
  return detector_test::conv(
      chw, kSize, s, channels,
      [level](int o, int i, int ky, int kx) { return weight(level, o, i, ky, kx); },
      [level, score_channel](int o) { return bias(level, o, score_channel(o)); });
}

bool v8ScoreChannel(int o) { return o >= 16; }
bool v7ScoreChannel(int o) { return o % 7 >= 4; }

// yolov8_tiny: logical[a][c] over strides 8, 16, 32.
std::vector<std::vector<double>> v8Heads(const std::vector<float>& chw) {
  std::vector<std::vector<double>> logical;
  const int strides[] = {8, 16, 32};
  for (int l = 0; l < 3; ++l) appendV8Level(conv(chw, l, strides[l], 19, v8ScoreChannel), logical);
  return logical;
}

// yolov7_tiny with its Sigmoid: logical[level][anchor][y][x][field].
V7Logical v7Heads(const std::vector<float>& chw) {
  V7Logical logical(2);
  const int strides[] = {8, 16};
  for (int l = 0; l < 2; ++l) {
    logical[l] = v7Level(conv(chw, l, strides[l], 14, v7ScoreChannel), 2, 7, refSigmoid);
  }
  return logical;
}

// A test image with structure: a bright square, a dark bar, a colour gradient.
std::vector<std::uint8_t> testImage(int w, int h) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      std::uint8_t* p = &rgb[(static_cast<std::size_t>(v) * w + u) * 3];
      const bool square = u > w / 5 && u < w / 2 && v > h / 4 && v < (3 * h) / 5;
      const bool bar = u > (2 * w) / 3 && u < (3 * w) / 4;
      p[0] = static_cast<std::uint8_t>(square ? 250 : (u * 255) / w);
      p[1] = static_cast<std::uint8_t>(bar ? 10 : (v * 255) / h);
      p[2] = static_cast<std::uint8_t>(square ? 30 : ((u + v) * 97) % 256);
    }
  return rgb;
}

class OpenCvYoloDetectorTest : public detector_test::DetectorTestDir {
 protected:
  void SetUp() override {
    if (std::system("/usr/bin/python3 -c 'import onnx, numpy' > /dev/null 2>&1") != 0) {
      GTEST_SKIP() << "python3-onnx / python3-numpy are missing (deploy/setup.sh installs "
                      "them): cannot write the test's ONNX graphs";
    }
    makeDir("divnav_opencv_yolo_");
    const std::string cmd = "/usr/bin/python3 " DIVNAV_SOURCE_DIR
                            "/test/unit/models/make_yolo_onnx.py '" +
                            dir_.string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    write("v8.names", "person\nchair\ndining table\n");
    write("v7.names", "chair\nsofa\n");
  }
  static std::string v8Card(const std::string& model, const std::string& extra = "",
                            int size = kSize) {
    return "kind: detector\nbackend: opencv\nmodel: " + model +
           "\npreprocess:\n  input_width_px: " + std::to_string(size) +
           "\n  input_height_px: " + std::to_string(size) +
           "\n  resize: letterbox\ndetector:\n  head: yolov8\n  class_names: v8.names\n"
           "  reg_max: 4\n  outputs: [output0]\n  score_threshold: 0.45\n  nms_iou: 0.5\n" +
           extra;
  }
  static std::string v7Card(const std::string& extra = "") {
    return "kind: detector\nbackend: opencv\nmodel: yolov7_tiny.onnx\npreprocess:\n"
           "  input_width_px: 64\n  input_height_px: 64\n  resize: letterbox\n"
           "detector:\n  head: yolov7\n  class_names: v7.names\n  strides: [8, 16]\n"
           "  anchors: [[10, 13, 16, 30], [30, 61, 62, 45]]\n  outputs: [p3, p4]\n"
           "  scores: probabilities\n  score_threshold: 0.2\n  nms_iou: 0.45\n" +
           extra;
  }
  static YoloDecodeConfig v8Config() {
    YoloDecodeConfig c =
        detector_test::yoloConfig(YoloHead::kYoloV8, 3, kSize, kSize, {8, 16, 32}, 0.45f, 0.5f);
    c.reg_max = 4;
    return c;
  }
  static YoloDecodeConfig v7Config() {
    YoloDecodeConfig c =
        detector_test::yoloConfig(YoloHead::kYoloV7, 2, kSize, kSize, {8, 16}, 0.2f, 0.45f);
    c.anchors = {{{10, 13}, {16, 30}}, {{30, 61}, {62, 45}}};
    c.logits = false;
    return c;
  }
  // The detector's input for `rgb`.
  static std::vector<float> input(const std::vector<std::uint8_t>& rgb, int w, int h) {
    return detector_test::letterboxInput(rgb, w, h, kSize);
  }
};

// As the reference (detector_test::expectDetections), and no instance ids.
void expectDetections(const std::vector<Detection>& got, const std::vector<RefBox>& want,
                      const std::vector<std::string>& labels) {
  detector_test::expectDetections(got, want, labels);
  if (::testing::Test::HasFatalFailure()) return;
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("detection " + std::to_string(i));
    EXPECT_EQ(got[i].instance_id, 0u);
  }
}

TEST_F(OpenCvYoloDetectorTest, TheGraphComputesTheHeadsOfTheWeightFormula) {
  // The raw output through cv::dnn directly against the loops: the test's premise.
  const auto rgb = testImage(kSize, kSize);
  const std::vector<float> chw = input(rgb, kSize, kSize);
  cv::dnn::Net net = cv::dnn::readNetFromONNX((dir_ / "yolov8_tiny.onnx").string());
  const int sizes[4] = {1, 3, kSize, kSize};
  net.setInput(cv::Mat(4, sizes, CV_32F, const_cast<float*>(chw.data())));
  const cv::Mat out = net.forward("output0");
  ASSERT_EQ(out.dims, 3);
  ASSERT_EQ(out.size[1], 19);
  ASSERT_EQ(out.size[2], 64 + 16 + 4);
  const auto logical = v8Heads(chw);
  double max_diff = 0.0;
  for (int c = 0; c < 19; ++c)
    for (int a = 0; a < 84; ++a)
      max_diff = std::max(max_diff, std::abs(out.ptr<float>()[c * 84 + a] - logical[a][c]));
  EXPECT_LT(max_diff, 1e-5);
}

TEST_F(OpenCvYoloDetectorTest, YoloV8DetectionsMatchTheReference) {
  const std::string card = write("v8.yaml", v8Card("yolov8_tiny.onnx"));
  auto det = loadDetector(card);
  ASSERT_TRUE(det.hasValue()) << det.status().toString();
  const auto rgb = testImage(kSize, kSize);
  // Asked: two known classes (one in other case), one the model does not know.
  const std::vector<std::string> classes{"Chair", "person", "spaceship"};
  std::vector<Detection> out;
  ASSERT_TRUE((*det)->detect({{rgb.data(), kSize, kSize}, {}}, classes, out).isOk());
  const std::vector<std::uint8_t> mask{1, 1, 0};
  const auto want = refDecodeV8(v8Heads(input(rgb, kSize, kSize)), v8Config(), mask,
                                InputTransform{}, kSize, kSize);
  ASSERT_GE(want.size(), 2u) << "the test image must give detections to compare";
  expectDetections(out, want, {"person", "Chair", "dining table"});
  auto* yolo = dynamic_cast<YoloDetectorBase*>(det->get());
  ASSERT_NE(yolo, nullptr);
  EXPECT_EQ(yolo->framesDetected(), 1u);
  EXPECT_EQ(yolo->unknownClassRequests(), 1u);

  // Only unknown classes: nothing detected, the model is not run, no error.
  ASSERT_TRUE((*det)->detect({{rgb.data(), kSize, kSize}, {}}, {"spaceship"}, out).isOk());
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(yolo->framesDetected(), 1u);
  EXPECT_EQ(yolo->unknownClassRequests(), 2u);
  // An empty image is rejected and counted.
  EXPECT_EQ((*det)->detect({{nullptr, 0, 0}, {}}, classes, out).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(yolo->framesRejected(), 1u);
}

TEST_F(OpenCvYoloDetectorTest, LetterboxedBoxesMapBackToTheImage) {
  const std::string card = write("v8.yaml", v8Card("yolov8_tiny.onnx"));
  auto det = loadDetector(card);
  ASSERT_TRUE(det.hasValue()) << det.status().toString();
  // 128 x 96 -> scale 0.5 into 64 x 48, padded by 8 rows on top: input = image * 0.5 + (0, 8).
  const int w = 128, h = 96;
  const auto rgb = testImage(w, h);
  std::vector<Detection> out;
  ASSERT_TRUE(
      (*det)->detect({{rgb.data(), w, h}, {}}, {"person", "chair", "dining table"}, out).isOk());
  const auto want = refDecodeV8(v8Heads(input(rgb, w, h)), v8Config(), {},
                                InputTransform{0.5f, 0.5f, 0.0f, 8.0f}, w, h);
  ASSERT_GE(want.size(), 2u);
  expectDetections(out, want, {"person", "chair", "dining table"});
  for (const Detection& d : out) {
    EXPECT_GE(d.box.x_min_px, 0);
    EXPECT_LE(d.box.x_max_px, w);
    EXPECT_GE(d.box.y_min_px, 0);
    EXPECT_LE(d.box.y_max_px, h);
  }
}

TEST_F(OpenCvYoloDetectorTest, YoloV7DetectionsMatchTheReference) {
  const std::string card = write("v7.yaml", v7Card());
  auto det = loadDetector(card);
  ASSERT_TRUE(det.hasValue()) << det.status().toString();
  const auto rgb = testImage(kSize, kSize);
  std::vector<Detection> out;
  ASSERT_TRUE((*det)->detect({{rgb.data(), kSize, kSize}, {}}, {"sofa", "chair"}, out).isOk());
  const auto want =
      refDecodeV7(v7Heads(input(rgb, kSize, kSize)), v7Config(), {}, {}, kSize, kSize);
  ASSERT_GE(want.size(), 2u);
  expectDetections(out, want, {"chair", "sofa"});
}

TEST_F(OpenCvYoloDetectorTest, ModelErrorsAtLoad) {
  {
    // Model file missing: the card loader says which.
    const auto s = loadDetector(write("a.yaml", v8Card("missing.onnx"))).status();
    EXPECT_EQ(s.code(), ErrorCode::kIo);
    EXPECT_NE(s.message().find("missing.onnx"), std::string::npos) << s.message();
  }
  {
    write("garbage.onnx", "this is not a protobuf");
    const auto s = loadDetector(write("b.yaml", v8Card("garbage.onnx"))).status();
    EXPECT_EQ(s.code(), ErrorCode::kParse);
    EXPECT_NE(s.message().find("b.yaml"), std::string::npos) << s.message();
  }
  {
    // Input 96 x 96 in the card, the graph's Reshape is for 64 x 64.
    const auto s = loadDetector(write("c.yaml", v8Card("yolov8_tiny.onnx", "", 96))).status();
    EXPECT_FALSE(s.isOk());
    EXPECT_NE(s.message().find("c.yaml"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("96x96"), std::string::npos) << s.message();
  }
  {
    // Four class names: the card expects 4*4 + 4 = 20 channels, the graph gives 19.
    write("v8.names", "person\nchair\ndining table\nbed\n");
    const auto s = loadDetector(write("d.yaml", v8Card("yolov8_tiny.onnx"))).status();
    EXPECT_EQ(s.code(), ErrorCode::kSizeMismatch);
    EXPECT_NE(s.message().find("1x19x84"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("1x20x84"), std::string::npos) << s.message();
    write("v8.names", "person\nchair\ndining table\n");
  }
  {
    // reg_max 16 instead of 4: 67 channels expected.
    std::string text = v8Card("yolov8_tiny.onnx");
    text.replace(text.find("reg_max: 4"), 10, "reg_max: 16");
    EXPECT_EQ(loadDetector(write("e.yaml", text)).status().code(), ErrorCode::kSizeMismatch);
  }
  {
    std::string text = v8Card("yolov8_tiny.onnx");
    text.replace(text.find("[output0]"), 9, "[logits]");
    const auto s = loadDetector(write("f.yaml", text)).status();
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(s.message().find("'logits'"), std::string::npos) << s.message();
  }
  {
    // The v7 graph has two outputs; the card names one.
    std::string text = v7Card();
    text.replace(text.find("[p3, p4]"), 8, "[p3]");
    EXPECT_EQ(loadDetector(write("g.yaml", text)).status().code(), ErrorCode::kInvalidArgument);
  }
}

TEST_F(OpenCvYoloDetectorTest, NaNOutputsRejectTheFrame) {
  auto det = loadDetector(write("nan.yaml", v8Card("yolov8_tiny_nan.onnx")));
  ASSERT_TRUE(det.hasValue()) << det.status().toString();
  const auto rgb = testImage(kSize, kSize);
  std::vector<Detection> out(2);
  const Status s = (*det)->detect({{rgb.data(), kSize, kSize}, {}}, {"chair"}, out);
  EXPECT_EQ(s.code(), ErrorCode::kNonFinite);
  EXPECT_NE(s.message().find("nan.yaml"), std::string::npos) << s.message();
  EXPECT_TRUE(out.empty());
  auto* yolo = dynamic_cast<YoloDetectorBase*>(det->get());
  ASSERT_NE(yolo, nullptr);
  EXPECT_EQ(yolo->framesRejected(), 1u);
  EXPECT_EQ(yolo->framesDetected(), 0u);
}

TEST_F(OpenCvYoloDetectorTest, DetectorSectionErrorsNameTheCardAndKey) {
  int cards = 0;
  // The card `text` does not load: the error names the card and `key`.
  const auto expectRefused = [&](const std::string& text, const std::string& key) {
    const std::string path = write("bad" + std::to_string(cards++) + ".yaml", text);
    const Status s = loadDetector(path).status();
    SCOPED_TRACE(key);
    EXPECT_FALSE(s.isOk());
    EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(key), std::string::npos) << s.message();
  };
  // Lines added to the detector section -> the key named.
  const std::vector<std::pair<std::string, std::string>> added = {
      {"  colour: red\n", "detector.colour"},
      {"  num_classes: 5\n", "detector.num_classes"},
      {"  anchors: [[1, 2]]\n", "detector.anchors"},
      {"  max_detections: 0\n", "detector.max_detections"},
      {"  strides: [8, 24]\n", "detector.strides"},
      {"  layout: channels_last\n", "detector.layout"},
      {"  scores: odds\n", "detector.scores"},
  };
  for (const auto& [extra, key] : added) expectRefused(v8Card("yolov8_tiny.onnx", extra), key);
  // Text of the card replaced (find -> replace) -> the key named.
  struct Edit {
    std::string find, replace, key;
  };
  const std::vector<Edit> edits = {
      {"head: yolov8", "head: yolov9", "detector.head"},
      {"reg_max: 4", "reg_max: four", "detector.reg_max"},
      {"class_names: v8.names", "class_names: none.names", "detector.class_names"},
      {"  outputs: [output0]\n", "", "detector.outputs"},
      {"score_threshold: 0.45", "score_threshold: 1.5", "detector.score_threshold"},
      {"nms_iou: 0.5", "nms_iou: -0.1", "detector.nms_iou"},
  };
  for (const Edit& e : edits) {
    std::string text = v8Card("yolov8_tiny.onnx");
    text.replace(text.find(e.find), e.find.size(), e.replace);
    expectRefused(text, e.key);
  }
  {
    std::string text = v7Card();
    text.replace(text.find("  anchors:"), 0, "  reg_max: 16\n");
    const Status s = loadDetector(write("v7bad.yaml", text)).status();
    EXPECT_NE(s.message().find("detector.reg_max"), std::string::npos) << s.message();
    text = v7Card();
    text.replace(text.find("  anchors: [[10, 13, 16, 30], [30, 61, 62, 45]]\n"), 48, "");
    const Status a = loadDetector(write("v7bad2.yaml", text)).status();
    EXPECT_NE(a.message().find("detector.anchors"), std::string::npos) << a.message();
  }
  {
    // No detector section at all.
    const std::string path = write("nosec.yaml",
                                   "kind: detector\nbackend: opencv\nmodel: yolov8_tiny.onnx\n"
                                   "preprocess:\n  input_width_px: 64\n  input_height_px: 64\n");
    const Status s = loadDetector(path).status();
    EXPECT_EQ(s.code(), ErrorCode::kParse);
    EXPECT_NE(s.message().find("detector"), std::string::npos) << s.message();
  }
  {
    // Not a detector card.
    const std::string path = write("enc.yaml",
                                   "kind: image_encoder\nbackend: opencv\nmodel: yolov8_tiny.onnx\n"
                                   "preprocess:\n  input_width_px: 64\n  input_height_px: 64\n"
                                   "image_encoder:\n  layout: feature_map\n  grid_rows: 8\n"
                                   "  grid_cols: 8\n  dim: 19\n");
    EXPECT_FALSE(loadDetector(path).hasValue());
  }
  {
    // backend torchscript with an ONNX file: not built -> kUnavailable; built -> libtorch
    // cannot load it (kParse).
    std::string text = v8Card("yolov8_tiny.onnx");
    text.replace(text.find("backend: opencv"), 15, "backend: torchscript");
    text.replace(text.find("  outputs: [output0]\n"), 21, "");
    const Status s = loadDetector(write("ts.yaml", text)).status();
    if (s.code() == ErrorCode::kUnavailable) {
      EXPECT_NE(s.message().find("not built"), std::string::npos) << s.message();
    } else {
      EXPECT_EQ(s.code(), ErrorCode::kParse) << s.message();
    }
  }
}

}  // namespace
}  // namespace divnav::models
