// The encode, detect and decompose stages with model cards (backend: model, text_encoder: model),
// made from YAML by the builtin registry as a layout makes them: each runs the card's model and
// publishes what the model gives (tiny TorchScript modules saved by the test, outputs worked out
// by hand). Without the TorchScript component the cards are refused at creation, saying why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/models/model_loader.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#if DIVNAV_TEST_HAVE_TORCH
#include <torch/script.h>
#endif

namespace divnav::graph {
namespace {

namespace fs = std::filesystem;
using namespace dataflow;

class ModelBackedStages : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divnav_model_stages_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ASSERT_TRUE(registerBuiltinStages(registry_));
    // An 8 x 8 input; a 2 x 2 grid of 3-d patches; a 4-d text embedding; one class, "cup".
    write("image.yaml",
          "kind: image_encoder\nbackend: torchscript\nmodel: image.pt\nmethod: encode_image\n"
          "preprocess: {input_width_px: 8, input_height_px: 8}\n"
          "image_encoder: {layout: feature_map, grid_rows: 2, grid_cols: 2, dim: 3}\n");
    write("merges.txt", "#version: 0.2\n");  // no merges: 256 + 256 + 2 tokens
    write("text.yaml",
          "kind: text_encoder\nbackend: torchscript\nmodel: text.pt\nmethod: encode_text\n"
          "text_encoder: {merges: merges.txt, context_length: 8, dim: 4}\n");
    write("names.txt", "cup\n");
    write("detector.yaml",
          "kind: detector\nbackend: torchscript\nmodel: detector.pt\n"
          "preprocess: {input_width_px: 32, input_height_px: 32, resize: letterbox}\n"
          "detector: {head: yolov8, class_names: names.txt, reg_max: 1, strides: [32]}\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  Expected<std::unique_ptr<Stage>> make(const std::string& type, const std::string& yaml) {
    return registry_.create(type, YAML::Load(yaml));
  }

  StageRegistry registry_;
  fs::path dir_;
};

#if DIVNAV_TEST_HAVE_TORCH

/// A w x h observation: pixel (u, v) has R = 8 u, G = 8 v, B = 100; depth 2 m; camera at the
/// origin looking along +x.
void fillObservation(ObservationMsg& o, int w, int h) {
  o.header.source_seq = 1;
  o.width_px = w;
  o.height_px = h;
  o.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      std::uint8_t* p = &o.rgb[(static_cast<std::size_t>(v) * w + u) * 3];
      p[0] = static_cast<std::uint8_t>(8 * u);
      p[1] = static_cast<std::uint8_t>(8 * v);
      p[2] = 100;
    }
  }
  o.depth_m.assign(static_cast<std::size_t>(w) * h, 2.0f);
  o.intrinsics = CameraIntrinsics::fromHorizontalFov(w, h, 90.0);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = Eigen::Vector3d(0, -1, 0);
  T.block<3, 1>(0, 1) = Eigen::Vector3d(0, 0, -1);
  T.block<3, 1>(0, 2) = Eigen::Vector3d(1, 0, 0);
  o.T_W_C = T;
}

TEST_F(ModelBackedStages, EncodeRunsTheCardsImageEncoder) {
  // The model: the mean of each 4 x 4 quadrant per channel (input 0-1: scale 1/255, no mean/std).
  torch::jit::Module m("QuadrantMeans");
  m.define(R"(
def encode_image(self, x):
    return torch.adaptive_avg_pool2d(x, [2, 2])
)");
  m.save(path("image.pt"));
  auto stage = make("encode", "{backend: torchscript, model_card: " + path("image.yaml") + "}");
  ASSERT_TRUE(stage) << stage.status().toString();
  Bus bus;
  Publisher<ObservationMsg> obs;
  Subscription<PatchEmbeddingsMsg> out;
  ASSERT_TRUE(bus.advertise(obs, topics::kObservation, "test"));
  ASSERT_TRUE(connectStage(**stage, bus));
  ASSERT_TRUE(bus.subscribe(out, topics::kPatchEmbeddings, Delivery::kQueue));
  bus.freeze();
  ASSERT_TRUE((*stage)->start());
  auto o = obs.loan();
  ASSERT_TRUE(o);
  fillObservation(*o, 8, 8);  // the model's size: no resampling
  obs.publish(std::move(o));
  (*stage)->tick({});
  auto e = out.take();
  ASSERT_TRUE(e) << "no patch embeddings";
  ASSERT_EQ(e->rows, 2);
  ASSERT_EQ(e->cols, 2);
  ASSERT_EQ(e->dim, 3);
  // Quadrant (r, c): mean R = 8 (4c + 1.5) / 255, mean G = 8 (4r + 1.5) / 255, B = 100 / 255;
  // then unit length.
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      const double R = 8.0 * (4 * c + 1.5), G = 8.0 * (4 * r + 1.5), B = 100.0;
      const double n = std::sqrt(R * R + G * G + B * B);
      const float* p = &e->data[static_cast<std::size_t>((r * 2 + c) * 3)];
      EXPECT_NEAR(p[0], R / n, 1e-5) << r << c;
      EXPECT_NEAR(p[1], G / n, 1e-5) << r << c;
      EXPECT_NEAR(p[2], B / n, 1e-5) << r << c;
    }
  }
}

TEST_F(ModelBackedStages, DecomposeEmbedsTheQueryWithTheCardsTextEncoder) {
  // The model: a fixed direction (1, 2, 2, 4) whatever the tokens: every text's embedding is
  // (1, 2, 2, 4) / 5.
  torch::jit::Module m("FixedText");
  m.register_buffer("v", torch::tensor({1.0f, 2.0f, 2.0f, 4.0f}).reshape({1, 4}));
  m.define(R"(
def encode_text(self, text):
    return self.v + 0.0 * text[:, :1]
)");
  m.save(path("text.pt"));
  auto stage = make("decompose", "{synchronous: true, text_encoder: model, text_encoder_card: " +
                                     path("text.yaml") + "}");
  ASSERT_TRUE(stage) << stage.status().toString();
  Bus bus;
  Publisher<InstructionMsg> in;
  Subscription<QuerySetMsg> out;
  ASSERT_TRUE(bus.advertise(in, topics::kInstruction, "test"));
  ASSERT_TRUE(connectStage(**stage, bus));
  ASSERT_TRUE(bus.subscribe(out, topics::kQuerySet, Delivery::kQueue));
  bus.freeze();
  ASSERT_TRUE((*stage)->start());
  auto i = in.loan();
  ASSERT_TRUE(i);
  i->query_id = 1;
  i->text = "find the cup on the table";
  in.publish(std::move(i));
  (*stage)->tick({});
  auto q = out.take();
  ASSERT_TRUE(q) << "no query set";
  ASSERT_EQ(q->embedding_dim, 4);
  ASSERT_GE(q->texts.size(), 2u);  // cup, table
  EXPECT_EQ(q->texts[0], "cup");
  const float want[4] = {0.2f, 0.4f, 0.4f, 0.8f};
  for (std::size_t t = 0; t < q->texts.size(); ++t) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(q->embeddings[t * 4 + k], want[k], 1e-6) << q->texts[t];
    }
  }
  (*stage)->stop();
}

TEST_F(ModelBackedStages, DetectRunsTheCardsDetectorAndPlacesTheBoxByDepth) {
  // The model: one anchor (stride 32 on a 32 x 32 input, centre (16, 16)); distances 0.25 stride
  // on every side: the box [8, 24) x [8, 24); class logit 10 (score sigmoid(10)).
  torch::jit::Module m("OneBox");
  m.register_buffer("head", torch::tensor({0.25f, 0.25f, 0.25f, 0.25f, 10.0f}).reshape({1, 5, 1}));
  m.define(R"(
def forward(self, x):
    return self.head + 0.0 * x.mean()
)");
  m.save(path("detector.pt"));
  auto stage = make("detect", "{backend: torchscript, model_card: " + path("detector.yaml") + "}");
  ASSERT_TRUE(stage) << stage.status().toString();
  // The stage's backend must be the card's (`model` takes the card's).
  auto wrong = make("detect", "{backend: opencv, model_card: " + path("detector.yaml") + "}");
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.status().message().find("is for torchscript"), std::string::npos)
      << wrong.status().toString();
  EXPECT_TRUE(make("detect", "{backend: model, model_card: " + path("detector.yaml") + "}"));
  Bus bus;
  Publisher<ObservationMsg> obs;
  Publisher<QuerySetMsg> qs;
  Subscription<DetectionsMsg> out;
  ASSERT_TRUE(bus.advertise(obs, topics::kObservation, "test"));
  ASSERT_TRUE(bus.advertise(qs, topics::kQuerySet, "test"));
  ASSERT_TRUE(connectStage(**stage, bus));
  ASSERT_TRUE(bus.subscribe(out, topics::kDetections, Delivery::kQueue));
  bus.freeze();
  ASSERT_TRUE((*stage)->start());
  auto q = qs.loan();
  ASSERT_TRUE(q);
  q->query_id = 1;
  q->texts = {"cup"};
  q->embedding_dim = 1;
  q->embeddings = {1.0f};
  q->decomposition.primary = "cup";
  qs.publish(std::move(q));
  auto o = obs.loan();
  ASSERT_TRUE(o);
  fillObservation(*o, 32, 32);
  obs.publish(std::move(o));
  (*stage)->tick({});
  auto d = out.take();
  ASSERT_TRUE(d) << "no detections";
  ASSERT_EQ(d->items.size(), 1u);
  const DetectionItem& it = d->items[0];
  EXPECT_EQ(it.detection.label, "cup");
  EXPECT_NEAR(it.detection.score, 1.0 / (1.0 + std::exp(-10.0)), 1e-6);
  EXPECT_EQ(it.detection.box.x_min_px, 8);
  EXPECT_EQ(it.detection.box.y_min_px, 8);
  EXPECT_EQ(it.detection.box.x_max_px, 24);
  EXPECT_EQ(it.detection.box.y_max_px, 24);
  // Depth 2 m through the box's centre pixel (15.5, 15.5) (pixels 8..23), which is the principal
  // point: 2 m straight ahead, along +x.
  ASSERT_TRUE(it.has_position);
  EXPECT_NEAR(it.position_W[0], 2.0, 1e-9);
  EXPECT_NEAR(it.position_W[1], 0.0, 1e-9);
  EXPECT_NEAR(it.position_W[2], 0.0, 1e-9);
}

#else

TEST_F(ModelBackedStages, WithoutTheComponentTheCardsAreRefusedSayingWhy) {
  ASSERT_FALSE(models::torchscriptBuilt());
  write("image.pt", "x");
  write("text.pt", "x");
  write("detector.pt", "x");
  for (const auto& [type, yaml] : std::vector<std::pair<std::string, std::string>>{
           {"encode", "{backend: model, model_card: " + path("image.yaml") + "}"},
           {"decompose", "{text_encoder: model, text_encoder_card: " + path("text.yaml") + "}"},
           {"detect", "{backend: model, model_card: " + path("detector.yaml") + "}"}}) {
    auto s = make(type, yaml);
    ASSERT_FALSE(s) << type;
    EXPECT_NE(s.status().message().find("not built"), std::string::npos)
        << type << ": " << s.status().toString();
  }
}

#endif

TEST_F(ModelBackedStages, ModelBackendsNeedTheirCard) {
  for (const auto& [type, yaml, key] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"encode", "{backend: model}", "model_card"},
           {"encode", "{backend: torchscript}", "model_card"},
           {"detect", "{backend: model}", "model_card"},
           {"detect", "{backend: opencv}", "model_card"},
           {"decompose", "{text_encoder: model}", "text_encoder_card"},
           {"encode", "{backend: vit}", "backend"},
           {"detect", "{backend: yolo}", "backend"},
           {"decompose", "{text_encoder: clip}", "text_encoder"}}) {
    auto s = make(type, yaml);
    ASSERT_FALSE(s) << type << " " << yaml;
    EXPECT_NE(s.status().message().find(key), std::string::npos)
        << type << ": " << s.status().toString();
  }
  auto missing = make("encode", "{backend: model, model_card: " + path("nope.yaml") + "}");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.status().message().find("nope.yaml"), std::string::npos);
}

}  // namespace
}  // namespace divnav::graph
