#include "divnav/models/model_card.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace divnav::models {
namespace {

namespace fs = std::filesystem;

class ModelCardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divnav_model_card_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "models");
    write("models/enc.pt", "not a real model");
    write("models/merges.txt", "#version: 0.2\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  static std::string imageCard(const std::string& extra_top = "",
                               const std::string& extra_pre = "") {
    return "kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n" + extra_top +
           "preprocess:\n  input_width_px: 224\n  input_height_px: 160\n" + extra_pre +
           "image_encoder:\n  layout: tokens\n  skip_tokens: 1\n  grid_rows: 5\n"
           "  grid_cols: 7\n  dim: 512\n";
  }

  /// The error of loading `text` as models/card.yaml; expects a failure.
  Status errorOf(const std::string& text) {
    auto card = loadModelCard(write("models/card.yaml", text));
    EXPECT_FALSE(card.hasValue());
    return card.status();
  }

  fs::path dir_;
};

TEST_F(ModelCardTest, ImageEncoderCardWithEveryField) {
  const std::string path = write(
      "models/clip.yaml",
      imageCard("name: clip-vit-b32\nmethod: encode_image\nthreads: 2\n",
                "  resize: stretch\n  channel_order: bgr\n  scale: 0.5\n"
                "  mean: [0.48145466, 0.4578275, 0.40821073]\n  std: [0.26862954, 0.26130258, "
                "0.27577711]\n  pad_value: 0\n"));
  auto card = loadModelCard(path);
  ASSERT_TRUE(card.hasValue()) << card.status().toString();
  EXPECT_EQ(card->card_path, path);
  EXPECT_EQ(card->name, "clip-vit-b32");
  EXPECT_EQ(card->kind, ModelKind::kImageEncoder);
  EXPECT_EQ(card->backend, ModelBackend::kTorchscript);
  EXPECT_EQ(fs::path(card->model_path), (dir_ / "models/enc.pt").lexically_normal());
  EXPECT_EQ(card->method, "encode_image");
  EXPECT_EQ(card->threads, 2);
  ASSERT_TRUE(card->preprocessing.has_value());
  const ImagePreprocessing& p = *card->preprocessing;
  EXPECT_EQ(p.input_width_px, 224);
  EXPECT_EQ(p.input_height_px, 160);
  EXPECT_EQ(p.resize, ResizeMode::kStretch);
  EXPECT_TRUE(p.bgr);
  EXPECT_FLOAT_EQ(p.scale, 0.5f);
  EXPECT_FLOAT_EQ(p.mean[1], 0.4578275f);
  EXPECT_FLOAT_EQ(p.std[2], 0.27577711f);
  EXPECT_EQ(p.pad_value, 0);
  ASSERT_TRUE(card->image_encoder.has_value());
  EXPECT_EQ(card->image_encoder->layout, ImageEncoderSection::Layout::kTokens);
  EXPECT_EQ(card->image_encoder->skip_tokens, 1);
  EXPECT_EQ(card->image_encoder->grid_rows, 5);
  EXPECT_EQ(card->image_encoder->grid_cols, 7);
  EXPECT_EQ(card->image_encoder->dim, 512);
  EXPECT_FALSE(card->text_encoder.has_value());
  EXPECT_TRUE(card->detector.IsNull());
}

TEST_F(ModelCardTest, Defaults) {
  auto card = loadModelCard(write("models/plain.yaml", imageCard()));
  ASSERT_TRUE(card.hasValue()) << card.status().toString();
  EXPECT_EQ(card->name, "plain");  // the card file's stem
  EXPECT_EQ(card->method, "forward");
  EXPECT_EQ(card->threads, 1);
  const ImagePreprocessing& p = *card->preprocessing;
  EXPECT_EQ(p.resize, ResizeMode::kStretch);
  EXPECT_FALSE(p.bgr);
  EXPECT_FLOAT_EQ(p.scale, 1.0f / 255.0f);
  EXPECT_FLOAT_EQ(p.mean[0], 0.0f);
  EXPECT_FLOAT_EQ(p.std[0], 1.0f);
  EXPECT_EQ(p.pad_value, 114);
}

TEST_F(ModelCardTest, TextEncoderCardResolvesTheMergesFile) {
  auto card = loadModelCard(
      write("models/text.yaml",
            "kind: text_encoder\nbackend: torchscript\nmodel: enc.pt\nmethod: encode_text\n"
            "text_encoder:\n  merges: merges.txt\n  dim: 64\n"));
  ASSERT_TRUE(card.hasValue()) << card.status().toString();
  EXPECT_EQ(card->kind, ModelKind::kTextEncoder);
  ASSERT_TRUE(card->text_encoder.has_value());
  EXPECT_EQ(fs::path(card->text_encoder->merges_path),
            (dir_ / "models/merges.txt").lexically_normal());
  EXPECT_EQ(card->text_encoder->context_length, 77);
  EXPECT_EQ(card->text_encoder->max_merges, 48894);
  EXPECT_EQ(card->text_encoder->dim, 64);
  EXPECT_EQ(card->text_encoder->prompt, "a {}");  // OneMap's "a " + query
  EXPECT_FALSE(card->preprocessing.has_value());
}

TEST_F(ModelCardTest, DetectorSectionIsKeptForTheDetectorLoader) {
  auto card = loadModelCard(write("models/det.yaml",
                                  "kind: detector\nbackend: opencv\nmodel: enc.pt\n"
                                  "preprocess: {input_width_px: 320, input_height_px: 320, "
                                  "resize: letterbox}\n"
                                  "detector:\n  classes: coco.names\n  score_threshold: 0.25\n"));
  ASSERT_TRUE(card.hasValue()) << card.status().toString();
  EXPECT_EQ(card->backend, ModelBackend::kOpencv);
  EXPECT_EQ(card->preprocessing->resize, ResizeMode::kLetterbox);
  ASSERT_TRUE(card->detector.IsMap());
  const CardSection det(card->card_path, card->detector, "detector");
  EXPECT_FLOAT_EQ(*det.getFloat("score_threshold"), 0.25f);
  EXPECT_TRUE(det.checkKeys({"classes", "score_threshold"}).isOk());
  const Status unknown = det.checkKeys({"classes"});
  EXPECT_EQ(unknown.code(), ErrorCode::kParse);
  EXPECT_NE(unknown.message().find("detector.score_threshold"), std::string::npos);
  const auto missing = det.getPath("classes");  // coco.names does not exist
  EXPECT_EQ(missing.status().code(), ErrorCode::kIo);
  EXPECT_NE(missing.status().message().find("coco.names"), std::string::npos);
  EXPECT_EQ(det.getInt("nms").status().code(), ErrorCode::kParse);  // required, absent
  EXPECT_EQ(*det.getInt("nms", 3), 3);
}

TEST_F(ModelCardTest, EveryErrorNamesTheCardAndTheKey) {
  struct Case {
    std::string text;
    ErrorCode code;
    std::string key;
  };
  const std::string text_head = "kind: text_encoder\nbackend: torchscript\nmodel: enc.pt\n";
  const Case cases[] = {
      {imageCard("colour: red\n"), ErrorCode::kParse, "colour"},
      {imageCard("", "  mena: [0, 0, 0]\n"), ErrorCode::kParse, "preprocess.mena"},
      {imageCard("", "  std: [1, 0, 1]\n"), ErrorCode::kInvalidArgument, "preprocess.std"},
      {imageCard("", "  mean: [1, 2]\n"), ErrorCode::kParse, "preprocess.mean"},
      {imageCard("", "  resize: squash\n"), ErrorCode::kParse, "preprocess.resize"},
      {imageCard("", "  channel_order: rbg\n"), ErrorCode::kParse, "preprocess.channel_order"},
      {imageCard("", "  pad_value: 300\n"), ErrorCode::kInvalidArgument, "preprocess.pad_value"},
      {imageCard("threads: many\n"), ErrorCode::kParse, "threads"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
       "preprocess: {input_width_px: 0, input_height_px: 4}\n"
       "image_encoder: {layout: tokens, grid_rows: 1, grid_cols: 1, dim: 4}\n",
       ErrorCode::kInvalidArgument, "preprocess.input_width_px"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
       "preprocess: {input_width_px: 4, input_height_px: 4}\n"
       "image_encoder: {layout: feature_map, skip_tokens: 1, grid_rows: 1, grid_cols: 1, dim: 4}\n",
       ErrorCode::kInvalidArgument, "image_encoder.skip_tokens"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
       "preprocess: {input_width_px: 4, input_height_px: 4}\n"
       "image_encoder: {layout: nchw, grid_rows: 1, grid_cols: 1, dim: 4}\n",
       ErrorCode::kParse, "image_encoder.layout"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
       "preprocess: {input_width_px: 4, input_height_px: 4}\n"
       "image_encoder: {layout: tokens, grid_rows: 1, grid_cols: 1}\n",
       ErrorCode::kParse, "image_encoder.dim"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
       "image_encoder: {layout: tokens, grid_rows: 1, grid_cols: 1, dim: 4}\n",
       ErrorCode::kParse, "preprocess"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
       "preprocess: {input_width_px: 4, input_height_px: 4}\n",
       ErrorCode::kParse, "image_encoder"},
      {imageCard() + "text_encoder: {merges: merges.txt, dim: 4}\n", ErrorCode::kParse,
       "text_encoder"},
      {"kind: image_encoder\nbackend: torchscript\nmodel: missing.pt\n"
       "preprocess: {input_width_px: 4, input_height_px: 4}\n"
       "image_encoder: {layout: tokens, grid_rows: 1, grid_cols: 1, dim: 4}\n",
       ErrorCode::kIo, "model"},
      {"backend: torchscript\nmodel: enc.pt\n", ErrorCode::kParse, "kind"},
      {"kind: segmenter\nbackend: torchscript\nmodel: enc.pt\n", ErrorCode::kParse, "kind"},
      {"kind: detector\nbackend: onnxruntime\nmodel: enc.pt\n", ErrorCode::kParse, "backend"},
      {text_head + "text_encoder: {dim: 4}\n", ErrorCode::kParse, "text_encoder.merges"},
      {text_head + "text_encoder: {merges: nope.txt, dim: 4}\n", ErrorCode::kIo,
       "text_encoder.merges"},
      {text_head + "text_encoder: {merges: merges.txt, dim: 4, context_length: 1}\n",
       ErrorCode::kInvalidArgument, "text_encoder.context_length"},
      {text_head + "text_encoder: {merges: merges.txt, dim: 4, vocab: v.json}\n", ErrorCode::kParse,
       "text_encoder.vocab"},
      {text_head + "text_encoder: {merges: merges.txt, dim: 4, prompt: a photo}\n",
       ErrorCode::kInvalidArgument, "text_encoder.prompt"},
      {text_head + "text_encoder: {merges: merges.txt, dim: 4, prompt: \"{} and {}\"}\n",
       ErrorCode::kInvalidArgument, "text_encoder.prompt"},
      {text_head + "preprocess: {input_width_px: 4, input_height_px: 4}\n"
                   "text_encoder: {merges: merges.txt, dim: 4}\n",
       ErrorCode::kParse, "preprocess"},
  };
  for (const Case& c : cases) {
    const Status s = errorOf(c.text);
    EXPECT_EQ(s.code(), c.code) << s.toString() << "\n" << c.text;
    EXPECT_NE(s.message().find("card.yaml"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(c.key + ":"), std::string::npos)
        << "expected key '" << c.key << "' in: " << s.message();
  }
}

TEST_F(ModelCardTest, UnreadableOrMalformedCards) {
  auto none = loadModelCard((dir_ / "models/none.yaml").string());
  EXPECT_EQ(none.status().code(), ErrorCode::kIo);
  EXPECT_NE(none.status().message().find("none.yaml"), std::string::npos);
  EXPECT_EQ(errorOf("kind: [unclosed\n").code(), ErrorCode::kParse);
  EXPECT_EQ(errorOf("- a list\n- not a map\n").code(), ErrorCode::kParse);
  EXPECT_EQ(errorOf("").code(), ErrorCode::kParse);
}

TEST(ModelCardPaths, ResolvedBesideTheCard) {
  EXPECT_EQ(resolveBesideCard("/a/b/card.yaml", "m.pt"), "/a/b/m.pt");
  EXPECT_EQ(resolveBesideCard("/a/b/card.yaml", "../m.pt"), "/a/m.pt");
  EXPECT_EQ(resolveBesideCard("/a/b/card.yaml", "/x/m.pt"), "/x/m.pt");
  EXPECT_EQ(resolveBesideCard("card.yaml", "m.pt"), "m.pt");
}

}  // namespace
}  // namespace divnav::models
