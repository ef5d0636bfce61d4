// `divnav map-rgbd --encoder CARD --text-encoder CARD --query TEXT` (issue 18): the job with model
// cards. With libtorch: tiny TorchScript modules saved by the test; without: the not-built error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "divnav/io/map_layer_image.hpp"
#include "divnav/mapping/rgbd_mapping_job.hpp"

#if DIVNAV_HAVE_TORCH
#include <torch/script.h>
#endif

namespace divnav {
namespace {

namespace fs = std::filesystem;

class RgbdMappingModels : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divnav_map_models_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    options_.format = "slambook2";
    options_.dir = fs::path(DIVNAV_SHARED_DIR) / "data/rgbd/slambook2_dining";
    options_.out = dir_ / "out";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  std::string imageCard(const std::string& model) {
    return write("image.yaml", "kind: image_encoder\nbackend: torchscript\nmodel: " + model +
                                   "\npreprocess: {input_width_px: 64, input_height_px: 48}\n"
                                   "image_encoder: {layout: feature_map, grid_rows: 6, "
                                   "grid_cols: 8, dim: 8}\n");
  }
  std::string textCard(const std::string& model) {
    write("merges.txt", "#version: 0.2\n");
    return write("text.yaml", "kind: text_encoder\nbackend: torchscript\nmodel: " + model +
                                  "\ntext_encoder: {merges: merges.txt, dim: 8}\n");
  }

  fs::path dir_;
  RgbdMappingJobOptions options_;
};

TEST_F(RgbdMappingModels, AQueryNeedsBothCards) {
  options_.query = "chair";
  auto r = runRgbdMappingJob(options_);
  ASSERT_FALSE(r.hasValue());
  EXPECT_EQ(r.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("--text-encoder"), std::string::npos);
}

TEST_F(RgbdMappingModels, AMissingCardIsAnError) {
  options_.encoder_card = (dir_ / "none.yaml").string();
  auto r = runRgbdMappingJob(options_);
  ASSERT_FALSE(r.hasValue());
  EXPECT_EQ(r.status().code(), ErrorCode::kIo);
  EXPECT_FALSE(fs::exists(options_.out / "summary.json"));
}

#if !DIVNAV_HAVE_TORCH

TEST_F(RgbdMappingModels, TorchscriptCardSaysTheComponentIsNotBuilt) {
  write("enc.pt", "a model file");
  options_.encoder_card = imageCard("enc.pt");
  auto r = runRgbdMappingJob(options_);
  ASSERT_FALSE(r.hasValue());
  EXPECT_EQ(r.status().code(), ErrorCode::kUnavailable);
  EXPECT_NE(r.status().message().find("not built"), std::string::npos) << r.status().message();
}

#else

constexpr int kDim = 8;

at::Tensor tensorOf(std::vector<float> v, at::IntArrayRef sizes) {
  return torch::from_blob(v.data(), sizes, torch::kFloat).clone();
}

/// A patchify convolution with zero weights and bias `b`: every patch is b / |b|, whatever the
/// image, so every observed cell's mean feature is b / |b| as well.
std::string saveConstantImageModule(const fs::path& path, const std::vector<float>& b,
                                    const std::string& factor = "") {
  torch::jit::Module m("ConstantImageEncoder");
  m.register_parameter("weight", torch::zeros({kDim, 3, 8, 8}), false);
  m.register_parameter("bias", tensorOf(b, {kDim}), false);
  m.define("def forward(self, x):\n    return torch.conv2d(x, self.weight, self.bias, [8, 8])" +
           factor + "\n");
  m.save(path.string());
  return path.filename().string();
}

/// A text encoder that answers q for every text.
std::string saveConstantTextModule(const fs::path& path, const std::vector<float>& q) {
  torch::jit::Module m("ConstantTextEncoder");
  m.register_parameter("q", tensorOf(q, {1, kDim}), false);
  m.define("def forward(self, text):\n    return self.q + 0.0 * text.sum()\n");
  m.save(path.string());
  return path.filename().string();
}

TEST_F(RgbdMappingModels, MapsWithTheCardsEncoderAndWritesTheQuerySimilarity) {
  // Every observed cell's mean feature F is |F| b/|b| (the map does not renormalise F), so
  // S = dot(F, q/|q|) = |F| cos(b, q). A first run with q = b measures |F| per cell (S = |F|);
  // the second, with another q, must give cos(b, q) times that in every cell.
  const std::vector<float> b = {1, 2, 0, -1, 0.5f, 0, 3, 1};
  const std::vector<float> q = {0.5f, -1, 2, 0, 1, 1, 0.25f, -0.5f};
  double bq = 0, bb = 0, qq = 0;
  for (int k = 0; k < kDim; ++k) {
    bq += b[k] * q[k];
    bb += b[k] * b[k];
    qq += q[k] * q[k];
  }
  const double cosine = bq / std::sqrt(bb * qq);
  options_.encoder_card = imageCard(saveConstantImageModule(dir_ / "img.pt", b));
  options_.query = "chair";
  auto run = [&](const std::vector<float>& query, const std::string& name) {
    options_.text_encoder_card = textCard(saveConstantTextModule(dir_ / (name + ".pt"), query));
    options_.out = dir_ / name;
    auto r = runRgbdMappingJob(options_);
    EXPECT_TRUE(r.hasValue()) << r.status().toString();
    EXPECT_TRUE(fs::exists(options_.out / "similarity.png"));
    auto sim = io::readFloatGridTiff(options_.out / "similarity.tiff");
    EXPECT_TRUE(sim.hasValue()) << sim.status().toString();
    return std::make_pair(std::move(r), sim.hasValue() ? sim->values : std::vector<float>{});
  };
  auto [r1, norm_f] = run(b, "along_b");
  auto [r2, sim] = run(q, "other");
  ASSERT_TRUE(r1.hasValue() && r2.hasValue());
  EXPECT_EQ(r2->frames_accepted, 5);
  EXPECT_GT(r2->observed_cells, 200);
  auto precision = io::readFloatGridTiff(options_.out / "precision.tiff");
  ASSERT_TRUE(precision.hasValue());
  ASSERT_EQ(sim.size(), precision->values.size());
  ASSERT_EQ(norm_f.size(), sim.size());
  std::int64_t observed = 0;
  float largest = 0.0f;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    if (precision->values[i] > 0.0f) {
      ++observed;
      ASSERT_GT(norm_f[i], 0.0f) << i;
      ASSERT_NEAR(sim[i], cosine * norm_f[i], 1e-4 * norm_f[i] + 1e-9) << i;
      largest = observed == 1 ? sim[i] : std::max(largest, sim[i]);
    } else {
      ASSERT_EQ(sim[i], 0.0f) << i;
    }
  }
  EXPECT_EQ(observed, r2->observed_cells);
  EXPECT_FLOAT_EQ(r2->max_similarity, largest);
  std::ifstream js(options_.out / "summary.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["feature_dim"].get<int>(), kDim);
  EXPECT_EQ(j["patch_grid"][0].get<int>(), 6);
  EXPECT_EQ(j["patch_grid"][1].get<int>(), 8);
  EXPECT_EQ(j["query"]["text"].get<std::string>(), "chair");
  EXPECT_NE(j["patch_encoder"].get<std::string>().find("image.yaml"), std::string::npos);
}

TEST_F(RgbdMappingModels, FramesTheEncoderRejectsAreCounted) {
  // NaN for every frame (the input is at most 1 after scaling: sqrt of a negative number).
  options_.encoder_card = imageCard(saveConstantImageModule(
      dir_ / "nan.pt", {1, 0, 0, 0, 0, 0, 0, 0}, " * torch.sqrt(x.mean() - 100.0)"));
  auto r = runRgbdMappingJob(options_);
  ASSERT_TRUE(r.hasValue()) << r.status().toString();
  EXPECT_EQ(r->frames_total, 5);
  EXPECT_EQ(r->frames_rejected, 5);
  EXPECT_EQ(r->frames_accepted, 0);
}

TEST_F(RgbdMappingModels, TextEncoderOfAnotherDimensionIsRefused) {
  options_.encoder_card =
      imageCard(saveConstantImageModule(dir_ / "img.pt", {1, 0, 0, 0, 0, 0, 0, 0}));
  torch::jit::Module m("Text4");
  m.register_parameter("q", torch::ones({1, 4}), false);
  m.define("def forward(self, text):\n    return self.q + 0.0 * text.sum()\n");
  m.save((dir_ / "t4.pt").string());
  write("merges.txt", "#version: 0.2\n");
  options_.text_encoder_card = write("t4.yaml",
                                     "kind: text_encoder\nbackend: torchscript\nmodel: t4.pt\n"
                                     "text_encoder: {merges: merges.txt, dim: 4}\n");
  options_.query = "chair";
  auto r = runRgbdMappingJob(options_);
  ASSERT_FALSE(r.hasValue());
  EXPECT_EQ(r.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("embedding space"), std::string::npos);
}

#endif

}  // namespace
}  // namespace divnav
