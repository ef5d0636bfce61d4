// Tiny TorchScript modules with known weights, built and saved by the test, loaded through the
// model loader, and compared with references computed here by plain loops.
#include <gtest/gtest.h>
#include <torch/script.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "divnav/models/model_loader.hpp"

namespace divnav::models {
namespace {

namespace fs = std::filesystem;

/// Known weights: 0.5 sin(0.37 i + seed).
std::vector<float> weights(std::size_t n, double seed) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<float>(0.5 * std::sin(0.37 * i + seed));
  return v;
}

at::Tensor tensorOf(std::vector<float> v, at::IntArrayRef sizes) {
  return torch::from_blob(v.data(), sizes, torch::kFloat).clone();
}

void normalise(std::vector<double>& v) {
  double n2 = 0;
  for (double x : v) n2 += x * x;
  for (double& x : v) x /= std::sqrt(n2);
}

// The image model: patch size 4 "patchify" convolution (3 -> kDim channels) over a 16 x 8 input
// (W x H): a 2 x 4 grid (rows x cols, deliberately not square).
constexpr int kW = 16, kH = 8, kPatch = 4, kRows = 2, kCols = 4, kDim = 5;
const std::vector<float> kConvW = weights(kDim * 3 * kPatch * kPatch, 0.1);
const std::vector<float> kConvB = weights(kDim, 2.0);
const std::vector<float> kCls = weights(kDim, 3.0);
const std::array<float, 3> kMean = {0.25f, 0.5f, 0.125f};
const std::array<float, 3> kStd = {0.5f, 0.25f, 2.0f};

/// A kW x kH test image with different content in every patch.
std::vector<std::uint8_t> testImage() {
  std::vector<std::uint8_t> rgb(kW * kH * 3);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      for (int ch = 0; ch < 3; ++ch)
        rgb[(v * kW + u) * 3 + ch] = static_cast<std::uint8_t>((u * 37 + v * 91 + ch * 53) % 256);
  return rgb;
}

/// The reference patch grid: preprocessing (same size, so no resampling), the convolution, and
/// the normalisation, by loops; patch (r, c) at r * kCols + c.
std::vector<double> referenceGrid(const std::vector<std::uint8_t>& rgb, bool bgr) {
  std::vector<double> grid;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      std::vector<double> e(kDim);
      for (int d = 0; d < kDim; ++d) {
        double acc = kConvB[d];
        for (int ch = 0; ch < 3; ++ch) {
          const int src = bgr ? 2 - ch : ch;
          for (int i = 0; i < kPatch; ++i)
            for (int j = 0; j < kPatch; ++j) {
              const int v = r * kPatch + i, u = c * kPatch + j;
              const double x = (rgb[(v * kW + u) * 3 + src] / 255.0 - kMean[ch]) / kStd[ch];
              acc += kConvW[((d * 3 + ch) * kPatch + i) * kPatch + j] * x;
            }
        }
        e[d] = acc;
      }
      normalise(e);
      grid.insert(grid.end(), e.begin(), e.end());
    }
  }
  return grid;
}

// The text model, CLIP-like: token embedding + positional embedding, tanh, the features at the
// end-of-text token (the argmax of the ids), a projection.
constexpr int kVocab = 520, kCtx = 8, kWidth = 6, kTextDim = 4;
const std::vector<float> kTokEmb = weights(kVocab * kWidth, 0.3);
const std::vector<float> kPosEmb = weights(kCtx * kWidth, 1.3);
const std::vector<float> kProj = weights(kWidth * kTextDim, 4.4);

// The merges of clip_tokenizer_test.cpp: 512 "ch", 513 "ir</w>", 514 "cha", 515 "chair</w>",
// 516 "ai", 517 "é</w>"; sot 518, eot 519.
const char* const kMerges =
    "#version: 0.2\nc h\ni r</w>\nch a\ncha ir</w>\na i\n\xC3\x83 \xC2\xA9</w>\n";

std::vector<double> referenceText(const std::vector<int>& tokens) {
  int eot_pos = 0;
  for (int i = 0; i < static_cast<int>(tokens.size()); ++i)
    if (tokens[i] > tokens[eot_pos]) eot_pos = i;
  std::vector<double> pooled(kWidth);
  for (int w = 0; w < kWidth; ++w)
    pooled[w] = std::tanh(kTokEmb[tokens[eot_pos] * kWidth + w] + kPosEmb[eot_pos * kWidth + w]);
  std::vector<double> out(kTextDim, 0.0);
  for (int d = 0; d < kTextDim; ++d)
    for (int w = 0; w < kWidth; ++w) out[d] += pooled[w] * kProj[w * kTextDim + d];
  normalise(out);
  return out;
}

class TorchscriptEncoders : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divnav_ts_enc_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "merges.txt") << kMerges;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Saves a module with the patchify weights (and a class token) and `source` as its methods.
  std::string saveImageModule(const std::string& name, const std::string& source,
                              int pos_tokens = 0) {
    torch::jit::Module m("TinyImageEncoder");
    m.register_parameter("weight", tensorOf(kConvW, {kDim, 3, kPatch, kPatch}), false);
    m.register_parameter("bias", tensorOf(kConvB, {kDim}), false);
    m.register_buffer("cls", tensorOf(kCls, {1, 1, kDim}));
    if (pos_tokens > 0) {
      m.register_buffer("pos", torch::zeros({1, pos_tokens, kDim}));
    }
    m.define(source);
    m.save(path(name));
    return path(name);
  }

  std::string saveTextModule(const std::string& name, const std::string& tail = "",
                             int vocab = kVocab) {
    torch::jit::Module m("TinyTextEncoder");
    m.register_parameter(
        "token_embedding",
        tensorOf(std::vector<float>(kTokEmb.begin(), kTokEmb.begin() + vocab * kWidth),
                 {vocab, kWidth}),
        false);
    m.register_parameter("positional", tensorOf(kPosEmb, {kCtx, kWidth}), false);
    m.register_parameter("proj", tensorOf(kProj, {kWidth, kTextDim}), false);
    m.define(R"(
def encode_text(self, text):
    x = torch.embedding(self.token_embedding, text) + self.positional
    x = torch.tanh(x)
    x = x[torch.arange(x.size(0)), text.argmax(-1)]
    return torch.matmul(x, self.proj))" +
             tail + "\n");
    m.save(path(name));
    return path(name);
  }

  std::string imageCard(const std::string& model, const std::string& layout, int rows = kRows,
                        const std::string& extra_pre = "", int width = kW) {
    const std::string text =
        "kind: image_encoder\nbackend: torchscript\nmodel: " + fs::path(model).filename().string() +
        "\nmethod: encode_image\npreprocess:\n  input_width_px: " + std::to_string(width) +
        "\n  input_height_px: " + std::to_string(kH) +
        "\n  mean: [0.25, 0.5, 0.125]\n  std: [0.5, 0.25, 2.0]\n" + extra_pre + "image_encoder:\n" +
        layout + "  grid_rows: " + std::to_string(rows) +
        "\n  grid_cols: " + std::to_string(width / kPatch) + "\n  dim: " + std::to_string(kDim) +
        "\n";
    const std::string card = path("image.yaml");
    std::ofstream(card) << text;
    return card;
  }

  /// `prompt` "": the card's default ("a {}"); the tests' token lists are for "{}".
  std::string textCard(const std::string& model, int dim = kTextDim,
                       const std::string& prompt = "{}") {
    const std::string card = path("text.yaml");
    std::ofstream(card) << "kind: text_encoder\nbackend: torchscript\nmodel: "
                        << fs::path(model).filename().string()
                        << "\nmethod: encode_text\ntext_encoder:\n  merges: merges.txt\n"
                           "  context_length: "
                        << kCtx << "\n  dim: " << dim << "\n"
                        << (prompt.empty() ? "" : "  prompt: \"" + prompt + "\"\n");
    return card;
  }

  fs::path dir_;
};

const char* const kFeatureMapSource = R"(
def encode_image(self, x):
    return torch.conv2d(x, self.weight, self.bias, [4, 4])
)";
const char* const kTokensSource = R"(
def encode_image(self, x):
    y = torch.conv2d(x, self.weight, self.bias, [4, 4])
    t = y.flatten(2).transpose(1, 2)
    return torch.cat([self.cls, t], 1)
)";

void expectGrid(const PatchGrid& grid, const std::vector<double>& ref) {
  ASSERT_EQ(grid.grid_rows, kRows);
  ASSERT_EQ(grid.grid_cols, kCols);
  ASSERT_EQ(grid.dim, kDim);
  ASSERT_EQ(grid.data.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(grid.data[i], ref[i], 2e-5) << "patch " << i / kDim << " feature " << i % kDim;
  }
  EXPECT_TRUE(grid.view().validate().isOk());
}

TEST_F(TorchscriptEncoders, FeatureMapGridMatchesTheReference) {
  ASSERT_TRUE(torchscriptBuilt());
  const std::string card =
      imageCard(saveImageModule("fm.pt", kFeatureMapSource), "  layout: feature_map\n");
  auto enc = loadPatchEncoder(card);
  ASSERT_TRUE(enc.hasValue()) << enc.status().toString();
  EXPECT_EQ((*enc)->gridRows(), kRows);
  EXPECT_EQ((*enc)->gridCols(), kCols);
  EXPECT_EQ((*enc)->dim(), kDim);
  const auto rgb = testImage();
  PatchGrid grid;
  ASSERT_TRUE((*enc)->encode({{rgb.data(), kW, kH}, {}}, grid).isOk());
  const auto ref = referenceGrid(rgb, false);
  expectGrid(grid, ref);
  // The same picture at twice the size (2 x 2 blocks): the stretch resize samples the block
  // centres exactly, so the grid is the same.
  std::vector<std::uint8_t> big(4 * rgb.size());
  for (int v = 0; v < 2 * kH; ++v)
    for (int u = 0; u < 2 * kW; ++u)
      for (int ch = 0; ch < 3; ++ch)
        big[(v * 2 * kW + u) * 3 + ch] = rgb[((v / 2) * kW + u / 2) * 3 + ch];
  PatchGrid grid2;
  ASSERT_TRUE((*enc)->encode({{big.data(), 2 * kW, 2 * kH}, {}}, grid2).isOk());
  expectGrid(grid2, ref);
  // Buffers are reused.
  const float* before = grid.data.data();
  ASSERT_TRUE((*enc)->encode({{rgb.data(), kW, kH}, {}}, grid).isOk());
  EXPECT_EQ(grid.data.data(), before);
}

TEST_F(TorchscriptEncoders, TokenLayoutSkipsTheClassTokenAndKeepsRowMajorOrder) {
  const std::string card =
      imageCard(saveImageModule("vit.pt", kTokensSource), "  layout: tokens\n  skip_tokens: 1\n",
                kRows, "  channel_order: bgr\n");
  auto enc = loadPatchEncoder(card);
  ASSERT_TRUE(enc.hasValue()) << enc.status().toString();
  const auto rgb = testImage();
  PatchGrid grid;
  ASSERT_TRUE((*enc)->encode({{rgb.data(), kW, kH}, {}}, grid).isOk());
  expectGrid(grid, referenceGrid(rgb, true));
}

TEST_F(TorchscriptEncoders, WrongShapesAndFilesAreRefusedAtLoad) {
  const std::string fm = saveImageModule("fm.pt", kFeatureMapSource);
  // The card expects 3 rows, the model gives 2.
  auto rows = loadPatchEncoder(imageCard(fm, "  layout: feature_map\n", 3));
  ASSERT_FALSE(rows.hasValue());
  EXPECT_EQ(rows.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_NE(rows.status().message().find("[1, 5, 2, 4]"), std::string::npos)
      << rows.status().message();
  // A feature map read as tokens.
  EXPECT_EQ(loadPatchEncoder(imageCard(fm, "  layout: tokens\n")).status().code(),
            ErrorCode::kSizeMismatch);
  // A model that only takes the size it was exported for (a fixed positional embedding of
  // 1 + 2 * 4 tokens) and a card with a 20 pixel wide input.
  const std::string fixed = saveImageModule("fixed.pt", R"(
def encode_image(self, x):
    y = torch.conv2d(x, self.weight, self.bias, [4, 4])
    t = torch.cat([self.cls, y.flatten(2).transpose(1, 2)], 1)
    return t + self.pos
)",
                                            1 + kRows * kCols);
  ASSERT_TRUE(
      loadPatchEncoder(imageCard(fixed, "  layout: tokens\n  skip_tokens: 1\n")).hasValue());
  auto wide =
      loadPatchEncoder(imageCard(fixed, "  layout: tokens\n  skip_tokens: 1\n", kRows, "", 20));
  ASSERT_FALSE(wide.hasValue());
  EXPECT_EQ(wide.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(wide.status().message().find("1 x 3 x 8 x 20"), std::string::npos)
      << wide.status().message();
  // Output that is not a tensor.
  const std::string tuple = saveImageModule("tuple.pt", R"(
def encode_image(self, x):
    y = torch.conv2d(x, self.weight, self.bias, [4, 4])
    return (y, y)
)");
  auto not_tensor = loadPatchEncoder(imageCard(tuple, "  layout: feature_map\n"));
  EXPECT_EQ(not_tensor.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_NE(not_tensor.status().message().find("not a tensor"), std::string::npos)
      << not_tensor.status().message();
  // No such method.
  const std::string fwd = saveImageModule("fwd.pt", R"(
def forward(self, x):
    return torch.conv2d(x, self.weight, self.bias, [4, 4])
)");
  auto method = loadPatchEncoder(imageCard(fwd, "  layout: feature_map\n"));
  EXPECT_EQ(method.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(method.status().message().find("encode_image"), std::string::npos);
  // Not a TorchScript file; a missing file.
  std::ofstream(path("junk.pt")) << "not a zip archive";
  EXPECT_EQ(loadPatchEncoder(imageCard(path("junk.pt"), "  layout: feature_map\n")).status().code(),
            ErrorCode::kParse);
  EXPECT_EQ(loadPatchEncoder(imageCard(path("gone.pt"), "  layout: feature_map\n")).status().code(),
            ErrorCode::kIo);
  // Resize modes that would not cover the whole image.
  for (const char* mode : {"center_crop", "letterbox"}) {
    auto crop = loadPatchEncoder(
        imageCard(fm, "  layout: feature_map\n", kRows, std::string("  resize: ") + mode + "\n"));
    EXPECT_EQ(crop.status().code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(crop.status().message().find("whole image"), std::string::npos);
  }
  // A text card is no image encoder.
  EXPECT_EQ(loadPatchEncoder(textCard(saveTextModule("t.pt"))).status().code(),
            ErrorCode::kInvalidArgument);
}

TEST_F(TorchscriptEncoders, BadFramesAreRejectedPerFrame) {
  // Output times sqrt(mean(x) - 0.25): NaN for a dark frame (mean 0 with these mean / std is
  // (0 - m) / s per channel: -0.5, -2, -0.0625, all < 0.25), finite for a bright one.
  const std::string nan = saveImageModule("nan.pt", R"(
def encode_image(self, x):
    y = torch.conv2d(x, self.weight, self.bias, [4, 4])
    return y * torch.sqrt(x.mean() - 0.25)
)");
  auto enc = loadPatchEncoder(imageCard(nan, "  layout: feature_map\n"));
  ASSERT_TRUE(enc.hasValue()) << enc.status().toString();
  std::vector<std::uint8_t> dark(kW * kH * 3, 0), bright(kW * kH * 3, 255);
  PatchGrid grid;
  grid.data.assign(3, 7.0f);
  const Status s = (*enc)->encode({{dark.data(), kW, kH}, {}}, grid);
  EXPECT_EQ(s.code(), ErrorCode::kNonFinite) << s.toString();
  EXPECT_EQ(grid.data, std::vector<float>(3, 7.0f));  // unchanged
  EXPECT_TRUE((*enc)->encode({{bright.data(), kW, kH}, {}}, grid).isOk());
  EXPECT_EQ((*enc)->encode({{nullptr, kW, kH}, {}}, grid).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ((*enc)->encode({{bright.data(), 0, 0}, {}}, grid).code(), ErrorCode::kInvalidArgument);
  // All-zero patches (no direction) are rejected too.
  const std::string zero = saveImageModule("zero.pt", R"(
def encode_image(self, x):
    return torch.conv2d(x, self.weight, self.bias, [4, 4]) * 0.0
)");
  auto z = loadPatchEncoder(imageCard(zero, "  layout: feature_map\n"));
  ASSERT_TRUE(z.hasValue());
  EXPECT_EQ((*z)->encode({{bright.data(), kW, kH}, {}}, grid).code(), ErrorCode::kNonFinite);
}

TEST_F(TorchscriptEncoders, TextEncoderPoolsTheEndOfTextToken) {
  auto enc = loadTextEncoder(textCard(saveTextModule("text.pt")));
  ASSERT_TRUE(enc.hasValue()) << enc.status().toString();
  EXPECT_EQ((*enc)->dim(), kTextDim);
  // Tokens worked out by hand (clip_tokenizer_test.cpp): "chair" = sot, chair</w>, eot;
  // "chairs" = sot, cha, i, r, s</w>, eot.
  const std::pair<const char*, std::vector<int>> cases[] = {
      {"chair", {518, 515, 519, 0, 0, 0, 0, 0}},
      {"A CHAIR", {518, 256 + 'a' - 33, 515, 519, 0, 0, 0, 0}},
      {"chairs", {518, 514, 'i' - 33, 'r' - 33, 256 + 's' - 33, 519, 0, 0}},
  };
  for (const auto& [text, tokens] : cases) {
    std::vector<float> out(kTextDim);
    ASSERT_TRUE((*enc)->encode(text, out).isOk()) << text;
    const auto ref = referenceText(tokens);
    for (int d = 0; d < kTextDim; ++d) EXPECT_NEAR(out[d], ref[d], 1e-5) << text << " " << d;
  }
  // The card's default prompt, "a {}" (OneMap's "a " + query): "chair" is given as "a chair",
  // the tokens of "A CHAIR" above.
  auto prompted = loadTextEncoder(textCard(saveTextModule("text_a.pt"), kTextDim, ""));
  ASSERT_TRUE(prompted.hasValue()) << prompted.status().toString();
  {
    std::vector<float> out(kTextDim);
    ASSERT_TRUE((*prompted)->encode("chair", out).isOk());
    const auto ref = referenceText({518, 256 + 'a' - 33, 515, 519, 0, 0, 0, 0});
    for (int d = 0; d < kTextDim; ++d) EXPECT_NEAR(out[d], ref[d], 1e-5) << d;
  }
  // Errors: output of the wrong size, bad UTF-8.
  std::vector<float> small(kTextDim - 1, 3.0f);
  EXPECT_EQ((*enc)->encode("chair", small).code(), ErrorCode::kSizeMismatch);
  std::vector<float> out(kTextDim, 3.0f);
  EXPECT_EQ((*enc)->encode("\xFF", out).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(out, std::vector<float>(kTextDim, 3.0f));
}

TEST_F(TorchscriptEncoders, TextEncoderErrors) {
  // The card says dim 7, the model gives 4.
  auto dim = loadTextEncoder(textCard(saveTextModule("text.pt"), 7));
  EXPECT_EQ(dim.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_NE(dim.status().message().find("[1, 4]"), std::string::npos) << dim.status().message();
  // A token embedding smaller than the vocabulary fails at load (the warm-up uses eot = 519).
  auto vocab = loadTextEncoder(textCard(saveTextModule("small.pt", "", 100)));
  EXPECT_EQ(vocab.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(vocab.status().message().find("vocabulary of 520"), std::string::npos)
      << vocab.status().message();
  // NaN for texts whose ids sum below 1200: the empty text (518 + 519) but not "chair".
  auto nan = loadTextEncoder(
      textCard(saveTextModule("nan.pt", " * torch.sqrt((text.sum() - 1200).float())")));
  ASSERT_TRUE(nan.hasValue()) << nan.status().toString();
  std::vector<float> out(kTextDim, 3.0f);
  EXPECT_EQ((*nan)->encode("", out).code(), ErrorCode::kNonFinite);
  EXPECT_EQ(out, std::vector<float>(kTextDim, 3.0f));
  EXPECT_TRUE((*nan)->encode("chair", out).isOk());
  // A missing merges file is an error of the card.
  fs::remove(dir_ / "merges.txt");
  auto merges = loadTextEncoder(textCard(saveTextModule("text2.pt")));
  EXPECT_EQ(merges.status().code(), ErrorCode::kIo);
  EXPECT_NE(merges.status().message().find("text_encoder.merges"), std::string::npos);
}

}  // namespace
}  // namespace divnav::models
