// Benchmarks of the belief map (issue 2). Run from a Release/RelWithDebInfo build:
//   build/bench/map/bm_map --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Results and the machine are reported in docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/mapping/mapper.hpp"
#include "divnav/query/similarity_engine.hpp"
#include "synthetic_frames.hpp"

namespace divnav {
namespace {

constexpr int kWidth = 640, kHeight = 480, kGridRows = 24, kGridCols = 24, kDim = 768;

/// A room-like frame: a level camera 0.9 m up in front of walls 1.5-4.5 m away, some holes.
testing::SyntheticFrame benchFrame(double yaw) {
  auto f =
      testing::makeWallFrame(kWidth, kHeight, 2.0f, testing::levelCameraPose(0.0, 0.0, 0.9, yaw),
                             kGridRows, kGridCols, kDim, 42);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      float d = 3.0f + 1.5f * std::sin(u * 0.01f) * std::cos(v * 0.013f);
      if ((u * 7 + v * 3) % 211 == 0) d = 0.0f;
      f.depth_m[static_cast<std::size_t>(v) * kWidth + u] = d;
    }
  // Unit patches.
  for (int p = 0; p < kGridRows * kGridCols; ++p) {
    double n = 0;
    for (int k = 0; k < kDim; ++k) n += f.patches[p * kDim + k] * f.patches[p * kDim + k];
    for (int k = 0; k < kDim; ++k) f.patches[p * kDim + k] /= static_cast<float>(std::sqrt(n));
  }
  return f;
}

IntegrationConfig configFor(int blur, int backend) {
  IntegrationConfig c =
      blur ? IntegrationConfig::simulation() : IntegrationConfig::oneMapReleased();
  c.backend = backend ? SparseBackend::kCholmod : SparseBackend::kCsr;
  return c;
}

void BM_PixelWeights(benchmark::State& state) {
  auto frame = benchFrame(0.0);
  PixelWeightScratch scratch;
  std::vector<float> w;
  const IntegrationConfig cfg;
  for (auto _ : state) {
    computePixelWeights(frame.input.depth, frame.input.intrinsics, cfg, scratch, w);
    benchmark::DoNotOptimize(w.data());
  }
  state.SetItemsProcessed(state.iterations() * kWidth * kHeight);
}
BENCHMARK(BM_PixelWeights)->Unit(benchmark::kMillisecond);

/// Integration of one 640x480 frame with 24x24x768 patches. Args: blur (0/1), backend (0 CSR, 1
/// CHOLMOD).
void BM_IntegrateFrame(benchmark::State& state) {
  auto frame = benchFrame(0.0);
  FeatureIntegrator integrator(GridGeometry{}, kDim, configFor(state.range(0), state.range(1)));
  CellMeasurements m;
  for (auto _ : state) {
    if (!integrator.integrate(frame.input, m).isOk()) state.SkipWithError("integrate failed");
    benchmark::DoNotOptimize(m.features.data());
  }
  state.counters["cells"] = static_cast<double>(m.size());
  state.counters["nnz"] = static_cast<double>(integrator.lastStats().operator_non_zeros);
}
BENCHMARK(BM_IntegrateFrame)
    ->ArgNames({"blur", "cholmod"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

/// Fusion of one frame's measurements into a map that already holds them (steady state).
void BM_FuseFrame(benchmark::State& state) {
  auto frame = benchFrame(0.0);
  BeliefMapConfig mc;
  mc.storage = state.range(0) ? FeatureStorage::kFloat16 : FeatureStorage::kFloat32;
  auto map = std::move(*BeliefMap::create(mc));
  FeatureIntegrator integrator(mc.grid, kDim, IntegrationConfig::simulation());
  CellMeasurements m;
  (void)integrator.integrate(frame.input, m);
  (void)map.integrate(m);
  for (auto _ : state) {
    if (!map.integrate(m).isOk()) state.SkipWithError("fuse failed");
  }
  state.counters["cells"] = static_cast<double>(m.size());
}
BENCHMARK(BM_FuseFrame)->ArgName("f16")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The mapper of the benchmarks: the simulation map with kDim features.
Mapper benchMapper() {
  MapperConfig mc;
  mc.map.feature_dim = kDim;
  mc.footprint_bonus = 0.0f;
  return std::move(*Mapper::create(mc));
}

/// Integration + fusion of a frame (the 25 ms target), camera turning so new cells keep coming.
void BM_IntegrateAndFuse(benchmark::State& state) {
  auto frame = benchFrame(0.0);
  Mapper mapper = benchMapper();
  const BeliefMap& map = mapper.map();
  int step = 0;
  for (auto _ : state) {
    frame.input.T_W_C = testing::levelCameraPose(0.0, 0.0, 0.9, 0.26 * (step++ % 24));
    if (!mapper.integrateFrame(frame.input).isOk()) state.SkipWithError("failed");
  }
  state.counters["cells"] = static_cast<double>(mapper.lastMeasurements().size());
  state.counters["tiles"] = static_cast<double>(map.allocatedTiles().size());
  state.counters["bytes_per_observed_cell"] =
      static_cast<double>(map.memoryBytes()) / static_cast<double>(map.counts().observed);
}
BENCHMARK(BM_IntegrateAndFuse)->Unit(benchmark::kMillisecond);

std::vector<float> unitQueries(int count) {
  std::vector<float> q(static_cast<std::size_t>(count) * kDim);
  for (int j = 0; j < count; ++j) {
    double n = 0;
    for (int k = 0; k < kDim; ++k) {
      q[j * kDim + k] = testing::hashUniform(777 + j * kDim + k);
      n += q[j * kDim + k] * q[j * kDim + k];
    }
    for (int k = 0; k < kDim; ++k) q[j * kDim + k] /= static_cast<float>(std::sqrt(n));
  }
  return q;
}

/// Incremental similarity + blend for 3 queries after one new frame (600x600 map, 768-d).
void BM_IncrementalSimilarity(benchmark::State& state) {
  auto frame = benchFrame(0.0);
  Mapper mapper = benchMapper();
  (void)mapper.integrateFrame(frame.input);
  const CellMeasurements m = mapper.lastMeasurements();
  (void)mapper.setQueries(unitQueries(3), 3);
  mapper.updateSimilarity();
  SimilarityUpdateStats stats;
  for (auto _ : state) {
    state.PauseTiming();
    (void)mapper.fuse(m);  // marks this frame's cells changed
    state.ResumeTiming();
    stats = mapper.updateSimilarity();
  }
  state.counters["cells"] = static_cast<double>(stats.cells_recomputed);
}
BENCHMARK(BM_IncrementalSimilarity)->Unit(benchmark::kMillisecond);

/// A fully observed 600x600 map with 768-d features (1.1 GB float32).
struct FullMap {
  std::unique_ptr<BeliefMap> map;
  explicit FullMap(FeatureStorage storage) {
    BeliefMapConfig mc;
    mc.storage = storage;
    map = std::make_unique<BeliefMap>(std::move(*BeliefMap::create(mc)));
    const int t = mc.tile_size_cells;
    MapTile tile;
    const std::size_t n = static_cast<std::size_t>(t) * t;
    tile.precision.assign(n, 1.0f);
    tile.checked_precision.assign(n, 0.0f);
    tile.obstacle.assign(n, 0.0f);
    std::vector<float> f(n * kDim);
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = testing::hashUniform(i) * 0.036f;
    if (storage == FeatureStorage::kFloat16) {
      tile.features_f16.resize(f.size());
      for (std::size_t i = 0; i < f.size(); ++i) tile.features_f16[i] = 0x2000;
    } else {
      tile.features_f32 = f;
    }
    for (int ty = 0; ty < map->tilesY(); ++ty)
      for (int tx = 0; tx < map->tilesX(); ++tx) {
        tile.tile_x = tx;
        tile.tile_y = ty;
        (void)map->putTile(tile);
      }
  }
};

void BM_FullSimilarityPass(benchmark::State& state) {
  static FullMap full32(FeatureStorage::kFloat32);
  static FullMap full16(FeatureStorage::kFloat16);
  FullMap& full = state.range(0) ? full16 : full32;
  SimilarityEngine engine(full.map->config());
  const auto q = unitQueries(3);
  std::size_t bytes = 0;
  for (int index : full.map->allocatedTiles()) {
    const MapTile& t = *full.map->tileByIndex(index);
    bytes += t.features_f32.size() * 4 + t.features_f16.size() * 2;
  }
  for (auto _ : state) {
    (void)engine.setQueries(q, 3);  // forces the full pass
    const auto stats = engine.update(*full.map);
    benchmark::DoNotOptimize(stats.cells_recomputed);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["feature_GB"] = static_cast<double>(bytes) / 1e9;
}
BENCHMARK(BM_FullSimilarityPass)
    ->ArgName("f16")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

/// The memory bound for the full pass: read the same feature bytes once (sum of floats, 8 lanes).
void BM_StreamFeatureBytes(benchmark::State& state) {
  static FullMap full32(FeatureStorage::kFloat32);
  std::size_t bytes = 0;
  for (auto _ : state) {
    float acc[8] = {};
    bytes = 0;
    for (int index : full32.map->allocatedTiles()) {
      const auto& f = full32.map->tileByIndex(index)->features_f32;
      const std::size_t n = f.size() / 8 * 8;
      for (std::size_t i = 0; i < n; i += 8)
        for (int l = 0; l < 8; ++l) acc[l] += f[i + l];
      bytes += f.size() * 4;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_StreamFeatureBytes)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_BlendFullMap(benchmark::State& state) {
  const std::size_t n = 600 * 600;
  std::vector<std::vector<float>> maps(3, std::vector<float>(n));
  for (int i = 0; i < 3; ++i)
    for (std::size_t c = 0; c < n; ++c) maps[i][c] = testing::hashUniform(i * n + c);
  const float* ptrs[3] = {maps[0].data(), maps[1].data(), maps[2].data()};
  std::vector<float> out(n);
  for (auto _ : state) {
    blendMinMax(ptrs, 3, n, 0.9f, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_BlendFullMap)->Unit(benchmark::kMillisecond);

void BM_ExplorationLayers(benchmark::State& state) {
  auto frame = benchFrame(0.0);
  Mapper mapper = benchMapper();
  for (int i = 0; i < 24; ++i) {
    frame.input.T_W_C = testing::levelCameraPose(0.0, 0.0, 0.9, 0.26 * i);
    (void)mapper.integrateFrame(frame.input);
  }
  ExplorationLayers layers;
  for (auto _ : state) {
    computeExplorationLayers(mapper.map(), layers);
    benchmark::DoNotOptimize(layers.navigable.data());
  }
}
BENCHMARK(BM_ExplorationLayers)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace divnav

BENCHMARK_MAIN();
