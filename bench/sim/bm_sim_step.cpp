// SIMULATION ONLY: one simulated step at the paper's camera (256x256, 79 deg): ray-cast render,
// simulated patch encoding (24x24 x 768) and simulated detection, separately and together.
// Run: build-sim/bench/sim/bm_sim_step --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <cmath>

#include "divnav/sim/agent.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_detector.hpp"
#include "divnav/sim/sim_random.hpp"
#include "divnav/sim/sim_vision_language_encoder.hpp"

namespace {

using namespace divnav;
using namespace divnav::sim;

struct Fixture {
  Scene scene;
  std::vector<Eigen::Matrix4d> poses;
  explicit Fixture(int size_px) {
    scene = std::move(*generateScene(1));
    Agent agent(scene, AgentConfig{});
    SimRandom rng(3);
    while (poses.size() < 32) {
      const auto& room = scene.rooms[rng.index(scene.rooms.size())];
      const AgentPose p{rng.uniform(room.x_min_m, room.x_max_m),
                        rng.uniform(room.y_min_m, room.y_max_m), rng.uniform(-M_PI, M_PI)};
      if (agent.isFree(p.x_m, p.y_m)) poses.push_back(cameraPose(p, AgentConfig{}));
    }
    camera.width_px = camera.height_px = size_px;
  }
  SimCameraConfig camera;
};

void BM_Render(benchmark::State& state) {
  Fixture fx(static_cast<int>(state.range(0)));
  RendererConfig rc;
  rc.camera = fx.camera;
  auto r = Renderer::create(fx.scene, rc);
  SimFrame f;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(r->render(fx.poses[i++ % fx.poses.size()], f));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(0));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)->Arg(256)->Arg(640)->ArgName("px")->Unit(benchmark::kMillisecond);

void BM_EncodePatches(benchmark::State& state) {
  Fixture fx(256);
  RendererConfig rc;
  auto r = Renderer::create(fx.scene, rc);
  SimFrame f;
  (void)r->render(fx.poses[0], f);
  SimEncoderConfig ec;
  ec.space.dim = static_cast<int>(state.range(0));
  auto enc = SimVisionLanguageEncoder::create(fx.scene, ec);
  PatchGrid grid;
  for (auto _ : state) {
    benchmark::DoNotOptimize(enc->encode(f.encoderInput(), grid));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodePatches)->Arg(768)->ArgName("dim")->Unit(benchmark::kMillisecond);

void BM_Detect(benchmark::State& state) {
  Fixture fx(256);
  auto r = Renderer::create(fx.scene, RendererConfig{});
  SimFrame f;
  (void)r->render(fx.poses[0], f);
  auto det = SimDetector::create(fx.scene, SimDetectorConfig{});
  const std::vector<std::string> classes = {"towel", "table", "remote"};
  std::vector<Detection> out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(det->detect(f.encoderInput(), classes, out));
  }
}
BENCHMARK(BM_Detect)->Unit(benchmark::kMillisecond);

/// The acceptance number: render + encode + detect for one frame at 256x256, f = 768, 24x24.
void BM_SimStep(benchmark::State& state) {
  Fixture fx(256);
  auto r = Renderer::create(fx.scene, RendererConfig{});
  auto enc = SimVisionLanguageEncoder::create(fx.scene, SimEncoderConfig{});
  auto det = SimDetector::create(fx.scene, SimDetectorConfig{});
  const std::vector<std::string> classes = {"towel", "table", "remote"};
  SimFrame f;
  PatchGrid grid;
  std::vector<Detection> out;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Matrix4d& T = fx.poses[i++ % fx.poses.size()];
    benchmark::DoNotOptimize(r->render(T, f));
    benchmark::DoNotOptimize(enc->encode(f.encoderInput(), grid));
    det->setCameraPosition(T(0, 3), T(1, 3), T(2, 3));
    benchmark::DoNotOptimize(det->detect(f.encoderInput(), classes, out));
    benchmark::ClobberMemory();
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimStep)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
