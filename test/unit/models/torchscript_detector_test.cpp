// The TorchScript YOLO detector (issue 18; built only with libtorch): tiny modules made here with
// torch::jit::Module::define and known weights produce raw heads; saved, loaded through
// loadDetector, their detections are compared with the heads computed in plain loops and
// decoded by the test's reference (yolo_reference.hpp).
#include "divnav/models/torchscript_detector.hpp"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "detector_test_support.hpp"
#include "divnav/models/model_loader.hpp"
#include "yolo_reference.hpp"

namespace divnav::models {
namespace {

using namespace yolo_reference;
using detector_test::appendV8Level;
using detector_test::expectDetections;
using detector_test::v7Level;

constexpr int kSize = 32;  // the modules' input

float weight(int level, int o, int i, int ky, int kx) {
  return static_cast<float>(
      0.06 * std::cos(0.3 + 0.9 * o + 1.7 * i + 0.41 * ky + 0.23 * kx + 0.8 * level));
}
float bias(int level, int o) { return static_cast<float>(0.05 * std::sin(2.0 * o + level)); }

torch::Tensor weightTensor(int level, int out_ch, int s) {
  torch::Tensor w = torch::empty({out_ch, 3, s, s}, torch::kFloat32);
  auto a = w.accessor<float, 4>();
  for (int o = 0; o < out_ch; ++o)
    for (int i = 0; i < 3; ++i)
      for (int ky = 0; ky < s; ++ky)
        for (int kx = 0; kx < s; ++kx) a[o][i][ky][kx] = weight(level, o, i, ky, kx);
  return w;
}
torch::Tensor biasTensor(int level, int out_ch) {
  torch::Tensor b = torch::empty({out_ch}, torch::kFloat32);
  for (int o = 0; o < out_ch; ++o) b[o] = bias(level, o);
  return b;
}

// The Conv of level `level` (kernel = stride = s) in loops: [o][y][x].
detector_test::ConvOutput conv(const std::vector<float>& chw, int level, int s, int channels) {
  return detector_test::conv(
      chw, kSize, s, channels,
      [level](int o, int i, int ky, int kx) { return weight(level, o, i, ky, kx); },
      [level](int o) { return bias(level, o); });
}

std::vector<std::uint8_t> testImage(int w, int h) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      std::uint8_t* p = &rgb[(static_cast<std::size_t>(v) * w + u) * 3];
      const bool blob = (u - w / 3) * (u - w / 3) + (v - h / 2) * (v - h / 2) < w * h / 16;
      p[0] = static_cast<std::uint8_t>(blob ? 240 : (u * 200) / w);
      p[1] = static_cast<std::uint8_t>((v * 255) / h);
      p[2] = static_cast<std::uint8_t>(blob ? 20 : ((u * 3 + v * 5) * 11) % 256);
    }
  return rgb;
}

std::vector<float> input(const std::vector<std::uint8_t>& rgb, int w, int h) {
  return detector_test::letterboxInput(rgb, w, h, kSize);
}

class TorchscriptDetectorTest : public detector_test::DetectorTestDir {
 protected:
  void SetUp() override {
    makeDir("divnav_ts_yolo_");
    std::ofstream(dir_ / "v8.names") << "chair\nbed\n";
    std::ofstream(dir_ / "v7.names") << "sofa\ntv\nplant\n";
  }
  std::string card(const std::string& model, const std::string& section) {
    return "kind: detector\nbackend: torchscript\nmodel: " + model +
           "\npreprocess:\n  input_width_px: 32\n  input_height_px: 32\n  resize: letterbox\n"
           "detector:\n" +
           section;
  }
  // YOLOv8-like: strides 8 and 16, reg_max 2, 2 classes (4 * 2 + 2 = 10 channels),
  // concatenated 1 x 10 x (16 + 4). `tail` is applied to the result (NaN / wrong-shape cases).
  std::string saveV8(const std::string& file, const std::string& tail = "out") {
    torch::jit::Module m("TinyYoloV8");
    m.register_parameter("w0", weightTensor(0, 10, 8), false);
    m.register_parameter("b0", biasTensor(0, 10), false);
    m.register_parameter("w1", weightTensor(1, 10, 16), false);
    m.register_parameter("b1", biasTensor(1, 10), false);
    m.define(R"JIT(
def forward(self, x):
    p3 = torch.conv2d(x, self.w0, self.b0, [8, 8])
    p4 = torch.conv2d(x, self.w1, self.b1, [16, 16])
    out = torch.cat([torch.flatten(p3, 2), torch.flatten(p4, 2)], 2)
    return )JIT" +
             tail + "\n");
    const std::string path = (dir_ / file).string();
    m.save(path);
    return path;
  }
  static std::string v8Section() {
    return "  head: yolov8\n  class_names: v8.names\n  strides: [8, 16]\n  reg_max: 2\n"
           "  score_threshold: 0.4\n  nms_iou: 0.6\n";
  }
  static YoloDecodeConfig v8Config() {
    YoloDecodeConfig c =
        detector_test::yoloConfig(YoloHead::kYoloV8, 2, kSize, kSize, {8, 16}, 0.4f, 0.6f);
    c.reg_max = 2;
    return c;
  }
};

std::vector<std::vector<double>> v8Heads(const std::vector<float>& chw) {
  std::vector<std::vector<double>> logical;
  for (int l = 0; l < 2; ++l) appendV8Level(conv(chw, l, l == 0 ? 8 : 16, 10), logical);
  return logical;
}

TEST_F(TorchscriptDetectorTest, YoloV8ModuleMatchesTheReference) {
  saveV8("v8.pt");
  auto det = loadDetector(write("v8.yaml", card("v8.pt", v8Section())));
  ASSERT_TRUE(det.hasValue()) << det.status().toString();
  for (const auto& [w, h, t] : {std::tuple{32, 32, InputTransform{}},
                                std::tuple{64, 48, InputTransform{0.5f, 0.5f, 0, 4}}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const auto rgb = testImage(w, h);
    std::vector<Detection> out;
    ASSERT_TRUE((*det)->detect({{rgb.data(), w, h}, {}}, {"bed", "chair"}, out).isOk());
    const auto want = refDecodeV8(v8Heads(input(rgb, w, h)), v8Config(), {}, t, w, h);
    ASSERT_GE(want.size(), 2u) << "the test image must give detections to compare";
    expectDetections(out, want, {"chair", "bed"});
  }
}

TEST_F(TorchscriptDetectorTest, YoloV7ChannelsLastTupleMatchesTheReference) {
  // Two levels (strides 8, 16), 2 anchors, 3 classes: fields 8, each level
  // view(1, 2, 8, g, g).permute(0, 1, 3, 4, 2): channels last, logits, returned as a tuple.
  torch::jit::Module m("TinyYoloV7");
  m.register_parameter("w0", weightTensor(0, 16, 8), false);
  m.register_parameter("b0", biasTensor(0, 16), false);
  m.register_parameter("w1", weightTensor(1, 16, 16), false);
  m.register_parameter("b1", biasTensor(1, 16), false);
  m.define(R"JIT(
def detect(self, x):
    p3 = torch.conv2d(x, self.w0, self.b0, [8, 8]).view(1, 2, 8, 4, 4).permute(0, 1, 3, 4, 2)
    p4 = torch.conv2d(x, self.w1, self.b1, [16, 16]).view(1, 2, 8, 2, 2).permute(0, 1, 3, 4, 2)
    return (p3, p4)
)JIT");
  m.save((dir_ / "v7.pt").string());
  const std::string section =
      "  head: yolov7\n  class_names: v7.names\n  strides: [8, 16]\n"
      "  anchors: [[6, 8, 12, 10], [20, 24, 30, 16]]\n  layout: channels_last\n"
      "  score_threshold: 0.15\n  nms_iou: 0.5\n";
  std::string text = card("v7.pt", section);
  text.replace(text.find("preprocess:"), 0, "method: detect\n");
  auto det = loadDetector(write("v7.yaml", text));
  ASSERT_TRUE(det.hasValue()) << det.status().toString();
  const auto rgb = testImage(kSize, kSize);
  std::vector<Detection> out;
  ASSERT_TRUE(
      (*det)->detect({{rgb.data(), kSize, kSize}, {}}, {"plant", "sofa", "tv"}, out).isOk());

  const std::vector<float> chw = input(rgb, kSize, kSize);
  V7Logical logical(2);
  for (int l = 0; l < 2; ++l) {
    logical[l] = v7Level(conv(chw, l, l == 0 ? 8 : 16, 16), 2, 8, [](double v) { return v; });
  }
  YoloDecodeConfig c =
      detector_test::yoloConfig(YoloHead::kYoloV7, 3, kSize, kSize, {8, 16}, 0.15f, 0.5f);
  c.anchors = {{{6, 8}, {12, 10}}, {{20, 24}, {30, 16}}};
  const auto want = refDecodeV7(logical, c, {}, {}, kSize, kSize);
  ASSERT_GE(want.size(), 2u);
  expectDetections(out, want, {"sofa", "tv", "plant"});
}

TEST_F(TorchscriptDetectorTest, ModelErrors) {
  {
    // NaN outputs: loads (shapes fine), every frame rejected and counted.
    saveV8("nan.pt", "torch.log(out)");
    auto det = loadDetector(write("nan.yaml", card("nan.pt", v8Section())));
    ASSERT_TRUE(det.hasValue()) << det.status().toString();
    const auto rgb = testImage(kSize, kSize);
    std::vector<Detection> out(1);
    const Status s = (*det)->detect({{rgb.data(), kSize, kSize}, {}}, {"chair"}, out);
    EXPECT_EQ(s.code(), ErrorCode::kNonFinite) << s.message();
    EXPECT_TRUE(out.empty());
    auto* yolo = dynamic_cast<YoloDetectorBase*>(det->get());
    ASSERT_NE(yolo, nullptr);
    EXPECT_EQ(yolo->framesRejected(), 1u);
  }
  {
    // Output of the wrong shape (one anchor cut off).
    saveV8("short.pt", "out[:, :, 1:]");
    const Status s = loadDetector(write("short.yaml", card("short.pt", v8Section()))).status();
    EXPECT_EQ(s.code(), ErrorCode::kSizeMismatch);
    EXPECT_NE(s.message().find("1x10x19"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("short.yaml"), std::string::npos) << s.message();
  }
  {
    // A return value that is not a tensor.
    saveV8("int.pt", "3");
    const Status s = loadDetector(write("int.yaml", card("int.pt", v8Section()))).status();
    EXPECT_FALSE(s.isOk());
  }
  {
    // Input size in the card that the module cannot take (the flatten gives 16 + 4 anchors only
    // for 32 x 32): 64 x 64 -> 64 + 16 anchors, the card expects 80: fine; 40 x 40 is refused by
    // the strides (16 does not divide 40).
    saveV8("v8.pt");
    std::string text = card("v8.pt", v8Section());
    text.replace(text.find("input_width_px: 32"), 18, "input_width_px: 40");
    const Status s = loadDetector(write("size.yaml", text)).status();
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(s.message().find("detector.strides"), std::string::npos) << s.message();
  }
  {
    saveV8("v8.pt");
    std::string text = card("v8.pt", v8Section());
    text.replace(text.find("preprocess:"), 0, "method: encode\n");
    const Status s = loadDetector(write("method.yaml", text)).status();
    EXPECT_EQ(s.code(), ErrorCode::kParse);
    EXPECT_NE(s.message().find("'encode'"), std::string::npos) << s.message();
  }
  {
    write("garbage.pt", "not a zip archive");
    const Status s = loadDetector(write("garbage.yaml", card("garbage.pt", v8Section()))).status();
    EXPECT_EQ(s.code(), ErrorCode::kParse);
    EXPECT_LT(s.message().size(), 1000u) << "no libtorch backtrace in the message";
  }
  {
    saveV8("v8.pt");
    const Status s =
        loadDetector(write("outputs.yaml", card("v8.pt", v8Section() + "  outputs: [a]\n")))
            .status();
    EXPECT_NE(s.message().find("detector.outputs"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace divnav::models
