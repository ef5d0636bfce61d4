// Per-frame time of the YOLO detectors (issue 18) on a random-weight YOLOv8n-like raw-head model:
// OpenCV DNN (ONNX) and TorchScript at 320x320 and 640x640 input, a 640x480 camera frame
// (letterbox + forward + decode + NMS), and the decode + NMS alone. Make the models first (into
// an ignored build folder, never committed), then run from a Release build:
//   /usr/bin/python3 bench/models/make_yolo_like.py build/bench_models
//   DIVNAV_BENCH_MODELS=build/bench_models build/bench/models/bm_detector
// Results: docs/perception.md ("Measured times").
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "divnav/models/model_loader.hpp"
#include "divnav/models/yolo_decode.hpp"
#include "divnav/models/yolo_detector_base.hpp"

namespace divnav {
namespace {

std::vector<std::uint8_t> cameraFrame(int w, int h) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  std::mt19937 rng(3);
  for (auto& v : rgb) v = static_cast<std::uint8_t>(rng() & 0xff);
  return rgb;
}

void detectorBench(benchmark::State& state, const char* backend) {
  const int size = static_cast<int>(state.range(0));
  const std::string dir = bench::modelsDir();
  const std::string card = dir + "/yolo_like_" + std::to_string(size) + "_" + backend + ".yaml";
  const auto detector = bench::loadCard(
      state, card, "bench/models/make_yolo_like.py " + dir + " (or set DIVNAV_BENCH_MODELS)",
      models::loadDetector);
  if (!detector) return;
  const int w = 640, h = 480;
  const auto rgb = cameraFrame(w, h);
  const std::vector<std::string> classes{"class0", "class56", "class62"};
  std::vector<Detection> out;
  if (!bench::timeSteps(
          state,
          [&] {
            return detector->detect({{rgb.data(), w, h}, {}}, classes, out);
          },
          out)) {
    return;
  }
  state.counters["detections"] = static_cast<double>(out.size());
}

void BM_OpenCvDetector(benchmark::State& state) { detectorBench(state, "opencv"); }
BENCHMARK(BM_OpenCvDetector)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TorchscriptDetector(benchmark::State& state) { detectorBench(state, "torchscript"); }
BENCHMARK(BM_TorchscriptDetector)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Decode + NMS alone on a YOLOv8 head (reg_max 16, 80 classes) whose class logits sit at
/// ultralytics' initial bias (few candidates) with `range(1)` anchors per level forced above
/// the threshold, all 80 classes asked.
void BM_DecodeV8(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  models::YoloDecodeConfig c;
  c.num_classes = 80;
  c.input_width_px = c.input_height_px = size;
  auto decoder = models::YoloDecoder::create(c);
  const int channels = 4 * 16 + 80;
  int anchors = 0;
  for (const int s : c.strides) anchors += (size / s) * (size / s);
  std::vector<float> head(static_cast<std::size_t>(channels) * anchors);
  std::mt19937 rng(5);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  for (int ch = 0; ch < channels; ++ch)
    for (int a = 0; a < anchors; ++a)
      head[static_cast<std::size_t>(ch) * anchors + a] = ch < 64 ? n01(rng) : n01(rng) - 9.0f;
  const int forced = static_cast<int>(state.range(1));
  for (int i = 0; i < forced; ++i) {
    const int a = static_cast<int>(rng() % static_cast<unsigned>(anchors));
    head[static_cast<std::size_t>(64 + static_cast<int>(rng() % 80)) * anchors + a] = 2.0f;
  }
  models::YoloTensorView view;
  view.data = head.data();
  view.rank = 3;
  view.dims = {1, channels, anchors, 0, 0};
  std::vector<models::YoloBox> out;
  if (!bench::timeSteps(
          state,
          [&] {
            return decoder->decode({&view, 1}, {}, {}, size, size, out);
          },
          out)) {
    return;
  }
  state.counters["detections"] = static_cast<double>(out.size());
}
BENCHMARK(BM_DecodeV8)
    ->Args({320, 20})
    ->Args({640, 20})
    ->Args({640, 1000})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace divnav

BENCHMARK_MAIN();
