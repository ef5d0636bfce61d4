// Benchmarks of the navigation algorithms (issue 6) on the simulation map size, 600 x 600 cells.
// Run from an optimised build:
//   build/bench/nav/bm_nav --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Results are in docs/navigation.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "divnav/map/exploration_layers.hpp"
#include "divnav/nav/a_star_planner.hpp"
#include "divnav/nav/cluster_extractor.hpp"
#include "divnav/nav/consensus_filter.hpp"
#include "divnav/nav/frontier_extractor.hpp"

namespace divnav::nav {
namespace {

constexpr int kSize = 600;

/// A house-like occupancy: outer walls, a grid of rooms with doors, random furniture boxes.
struct BenchWorld {
  GridGeometry grid{kSize, kSize, 0.1};
  ExplorationLayers layers;
  std::vector<float> s_comb;
};

BenchWorld makeWorld(double explored_radius_m) {
  BenchWorld w;
  const std::size_t n = static_cast<std::size_t>(kSize) * kSize;
  auto& L = w.layers;
  L.size_x = L.size_y = kSize;
  L.observed.assign(n, 0);
  L.explored.assign(n, 0);
  L.checked.assign(n, 0);
  L.occupied.assign(n, 0);
  L.navigable.assign(n, 1);
  w.s_comb.assign(n, 0.0f);
  auto occupy = [&](int ix, int iy) {
    if (ix >= 0 && iy >= 0 && ix < kSize && iy < kSize) L.occupied[iy * kSize + ix] = 1;
  };
  // Rooms 6 m x 6 m (60 cells), walls with a 1 m door in the middle of every wall.
  for (int k = 0; k <= kSize; k += 60)
    for (int t = 0; t < kSize; ++t) {
      if (t % 60 >= 25 && t % 60 < 35) continue;
      occupy(k, t);
      occupy(t, k);
    }
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pos(0, kSize - 1), size(3, 12);
  for (int b = 0; b < 600; ++b) {
    const int x0 = pos(rng), y0 = pos(rng), sx = size(rng), sy = size(rng);
    for (int y = y0; y < y0 + sy; ++y)
      for (int x = x0; x < x0 + sx; ++x) occupy(x, y);
  }
  // N: occupied dilated by one cell (3x3, the 0.2 m agent at 0.1 m).
  for (int iy = 0; iy < kSize; ++iy)
    for (int ix = 0; ix < kSize; ++ix) {
      bool free = true;
      for (int dy = -1; dy <= 1 && free; ++dy)
        for (int dx = -1; dx <= 1 && free; ++dx) {
          const int x = ix + dx, y = iy + dy;
          free = !(x >= 0 && y >= 0 && x < kSize && y < kSize && L.occupied[y * kSize + x]);
        }
      L.navigable[iy * kSize + ix] = free ? 1 : 0;
    }
  // Observed within 1.6x the explored radius around the centre, with a noisy edge; S smooth +
  // noise.
  std::uniform_real_distribution<float> noise(-0.05f, 0.05f);
  for (int iy = 0; iy < kSize; ++iy)
    for (int ix = 0; ix < kSize; ++ix) {
      const double x = (ix - kSize / 2) * 0.1, y = (iy - kSize / 2) * 0.1;
      const double r = std::hypot(x, y) + 0.3 * std::sin(5.0 * std::atan2(y, x));
      const std::size_t i = static_cast<std::size_t>(iy) * kSize + ix;
      L.observed[i] = r < 1.6 * explored_radius_m;
      L.explored[i] = r < explored_radius_m;
      L.checked[i] = r < 0.3 * explored_radius_m;
      if (L.observed[i]) {
        w.s_comb[i] =
            static_cast<float>(0.2 + 0.1 * std::sin(x * 0.9) * std::cos(y * 0.7)) + noise(rng);
      }
    }
  return w;
}

void BM_AStar600(benchmark::State& state) {
  BenchWorld w = makeWorld(10.0);
  AStarPlanner planner;
  if (!planner.setMap(w.grid, w.layers.navigable, w.layers.occupied)) {
    state.SkipWithError("setMap failed");
    return;
  }
  Path path;
  path.cells.reserve(static_cast<std::size_t>(kSize) * kSize);
  // Corner room to opposite corner room (about 50 m of path), or a medium query.
  const bool far = state.range(0) == 1;
  const CellIndex s = far ? CellIndex{30, 30} : CellIndex{250, 250};
  const CellIndex t = far ? CellIndex{570, 570} : CellIndex{390, 330};
  std::int64_t expansions = 0;
  for (auto _ : state) {
    const PlanResult r = planner.plan(s, t, path);
    if (!r.ok()) {
      state.SkipWithError(planErrorName(r.error));
      return;
    }
    expansions = r.expansions;
    benchmark::DoNotOptimize(path.cells.data());
  }
  state.counters["expansions"] = static_cast<double>(expansions);
  state.counters["path_m"] = path.length_m;
  state.counters["expansions_per_s"] = benchmark::Counter(
      static_cast<double>(expansions), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_AStar600)->Arg(0)->Arg(1)->ArgName("far")->Unit(benchmark::kMillisecond);

void BM_PlannerSetMap600(benchmark::State& state) {
  BenchWorld w = makeWorld(10.0);
  AStarPlanner planner;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner.setMap(w.grid, w.layers.navigable, w.layers.occupied));
  }
  state.SetItemsProcessed(state.iterations() * kSize * kSize);
}
BENCHMARK(BM_PlannerSetMap600)->Unit(benchmark::kMillisecond);

void BM_Frontiers600(benchmark::State& state) {
  BenchWorld w = makeWorld(static_cast<double>(state.range(0)));
  FrontierExtractor fx;
  std::vector<NavCandidate> out;
  out.reserve(4096);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fx.extract(w.grid, w.layers, w.s_comb, out));
  }
  state.counters["frontiers"] = static_cast<double>(out.size());
  state.counters["frontier_cells"] = static_cast<double>(fx.lastStats().frontier_cells);
  state.SetItemsProcessed(state.iterations() * kSize * kSize);
}
BENCHMARK(BM_Frontiers600)
    ->Arg(5)
    ->Arg(15)
    ->ArgName("explored_radius_m")
    ->Unit(benchmark::kMillisecond);

void BM_Clusters600(benchmark::State& state) {
  BenchWorld w = makeWorld(static_cast<double>(state.range(0)));
  ClusterExtractor cx;
  std::vector<NavCandidate> out;
  out.reserve(4096);
  for (auto _ : state) {
    benchmark::DoNotOptimize(cx.extract(w.grid, w.layers, w.s_comb, out));
  }
  state.counters["clusters"] = static_cast<double>(out.size());
  state.SetItemsProcessed(state.iterations() * kSize * kSize);
}
BENCHMARK(BM_Clusters600)
    ->Arg(5)
    ->Arg(15)
    ->ArgName("explored_radius_m")
    ->Unit(benchmark::kMillisecond);

void BM_FrontiersAndClusters600(benchmark::State& state) {
  BenchWorld w = makeWorld(15.0);
  FrontierExtractor fx;
  ClusterExtractor cx;
  std::vector<NavCandidate> f, c;
  f.reserve(4096);
  c.reserve(4096);
  for (auto _ : state) {
    benchmark::DoNotOptimize(fx.extract(w.grid, w.layers, w.s_comb, f));
    benchmark::DoNotOptimize(cx.extract(w.grid, w.layers, w.s_comb, c));
  }
  state.counters["candidates"] = static_cast<double>(f.size() + c.size());
}
BENCHMARK(BM_FrontiersAndClusters600)->Unit(benchmark::kMillisecond);

void BM_ConsensusThreshold600(benchmark::State& state) {
  BenchWorld w = makeWorld(15.0);
  ConsensusFilter filter(5.0, static_cast<std::size_t>(kSize) * kSize);
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.update(w.s_comb, w.layers.observed));
  }
  state.SetItemsProcessed(state.iterations() * kSize * kSize);
}
BENCHMARK(BM_ConsensusThreshold600)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace divnav::nav

BENCHMARK_MAIN();
