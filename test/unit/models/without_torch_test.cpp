// Built only without the TorchScript component: a torchscript card is refused with kUnavailable
// saying the component is not built (and how to build it); card errors still come first.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "divnav/models/model_loader.hpp"

namespace divnav::models {
namespace {

namespace fs = std::filesystem;

TEST(ModelsWithoutTorch, TorchscriptCardsSayTheComponentIsNotBuilt) {
  EXPECT_FALSE(torchscriptBuilt());
  const fs::path dir =
      fs::temp_directory_path() / ("divnav_no_torch_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "enc.pt") << "a model file";
  std::ofstream(dir / "merges.txt") << "#version: 0.2\n";
  std::ofstream(dir / "image.yaml")
      << "kind: image_encoder\nbackend: torchscript\nmodel: enc.pt\n"
         "preprocess: {input_width_px: 224, input_height_px: 224}\n"
         "image_encoder: {layout: tokens, skip_tokens: 1, grid_rows: 7, grid_cols: 7, dim: 512}\n";
  std::ofstream(dir / "text.yaml") << "kind: text_encoder\nbackend: torchscript\nmodel: enc.pt\n"
                                      "text_encoder: {merges: merges.txt, dim: 512}\n";
  std::ofstream(dir / "gone.yaml") << "kind: text_encoder\nbackend: torchscript\nmodel: gone.pt\n"
                                      "text_encoder: {merges: merges.txt, dim: 512}\n";
  auto image = loadPatchEncoder((dir / "image.yaml").string());
  ASSERT_FALSE(image.hasValue());
  EXPECT_EQ(image.status().code(), ErrorCode::kUnavailable);
  EXPECT_NE(image.status().message().find("not built"), std::string::npos);
  EXPECT_NE(image.status().message().find("DIVNAV_WITH_TORCH"), std::string::npos);
  auto text = loadTextEncoder((dir / "text.yaml").string());
  ASSERT_FALSE(text.hasValue());
  EXPECT_EQ(text.status().code(), ErrorCode::kUnavailable);
  EXPECT_NE(text.status().message().find("not built"), std::string::npos);
  // The card is still checked first: a missing model file is that error, not "not built".
  EXPECT_EQ(loadTextEncoder((dir / "gone.yaml").string()).status().code(), ErrorCode::kIo);
  // And a card of the wrong kind is refused as such.
  EXPECT_EQ(loadPatchEncoder((dir / "text.yaml").string()).status().code(),
            ErrorCode::kInvalidArgument);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace divnav::models
