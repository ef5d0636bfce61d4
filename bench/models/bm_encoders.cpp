// Per-frame time of the TorchScript image and text encoders (issue 18) on random-weight models of
// the real architectures: CLIP ViT-B/32 patch tokens at 224 x 224 (7 x 7 x 512), ConvNeXt-T
// features at the paper's 768 x 768 (24 x 24 x 768), the CLIP text towers at 77 tokens (512 and
// 768 wide), each from a 640 x 480 camera frame / a short query, preprocessing and normalisation
// included; and the preprocessing alone. Make the models first (into an ignored build folder,
// never committed), then run from a Release build:
//   /usr/bin/python3 bench/models/make_encoders.py build/bench_models [--large]
//   DIVNAV_BENCH_MODELS=build/bench_models build/bench/models/bm_encoders
// Results: docs/perception.md ("Measured times").
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "divnav/models/image_preprocess.hpp"
#include "divnav/models/model_loader.hpp"

namespace divnav {
namespace {

std::vector<std::uint8_t> cameraFrame(int w, int h) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> d(0, 255);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(d(rng));
  return rgb;
}

/// The encoder of the card `name` in the models folder through `load`; nullptr with the
/// benchmark skipped when it cannot be had.
template <class Encoder>
std::unique_ptr<Encoder> loadEncoder(
    benchmark::State& state, const char* name,
    Expected<std::unique_ptr<Encoder>> (*load)(const std::string&)) {
  if (!models::torchscriptBuilt()) {
    state.SkipWithError("the TorchScript component is not built");
    return nullptr;
  }
  return bench::loadCard(state, bench::modelsDir() + "/" + name + ".yaml",
                         "bench/models/make_encoders.py first", load);
}

void imageEncoder(benchmark::State& state, const char* name) {
  const auto enc = loadEncoder(state, name, models::loadPatchEncoder);
  if (!enc) return;
  const auto rgb = cameraFrame(640, 480);
  PatchGrid grid;
  if (!bench::timeSteps(
          state,
          [&] {
            return enc->encode({{rgb.data(), 640, 480}, {}}, grid);
          },
          grid.data)) {
    return;
  }
  state.SetLabel(std::to_string(grid.grid_rows) + "x" + std::to_string(grid.grid_cols) + "x" +
                 std::to_string(grid.dim) + " from 640x480");
}

void textEncoder(benchmark::State& state, const char* name) {
  const auto enc = loadEncoder(state, name, models::loadTextEncoder);
  if (!enc) return;
  std::vector<float> out(static_cast<std::size_t>(enc->dim()));
  if (!bench::timeSteps(
          state, [&] { return enc->encode("a chair next to the sofa", out); }, out)) {
    return;
  }
  state.SetLabel("77 tokens -> " + std::to_string(out.size()));
}

void BM_ClipVitB32Patches224(benchmark::State& s) { imageEncoder(s, "clip_vit_b32_visual"); }
void BM_ConvnextTiny768(benchmark::State& s) { imageEncoder(s, "convnext_tiny_768"); }
void BM_ConvnextLarge768(benchmark::State& s) { imageEncoder(s, "convnext_large_768"); }
void BM_ClipTextB(benchmark::State& s) { textEncoder(s, "clip_text_b"); }
void BM_ClipTextL(benchmark::State& s) { textEncoder(s, "clip_text_l"); }

void BM_Preprocess(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  models::ImagePreprocessing p;
  p.input_width_px = size;
  p.input_height_px = size;
  p.mean = {0.48145466f, 0.4578275f, 0.40821073f};
  p.std = {0.26862954f, 0.26130258f, 0.27577711f};
  const auto rgb = cameraFrame(640, 480);
  std::vector<float> chw;
  for (auto _ : state) {
    if (!models::preprocessImage({rgb.data(), 640, 480}, p, chw)) std::abort();
    benchmark::DoNotOptimize(chw.data());
  }
  state.SetLabel("640x480 -> " + std::to_string(size) + "x" + std::to_string(size));
}

BENCHMARK(BM_Preprocess)->Arg(224)->Arg(768)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClipVitB32Patches224)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_ConvnextTiny768)->Unit(benchmark::kMillisecond)->MinTime(5.0);
BENCHMARK(BM_ConvnextLarge768)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ClipTextB)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_ClipTextL)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
}  // namespace divnav

BENCHMARK_MAIN();
