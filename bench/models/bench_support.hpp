#pragma once
// What the model benchmarks share: where the made models are, loading a model card (or skipping
// the benchmark with the reason) and the timed loop over a call that returns a Status.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "divnav/models/model_loader.hpp"

namespace divnav::bench {

/// The folder the make_*.py scripts wrote the models and cards into: DIVNAV_BENCH_MODELS, by
/// default build/bench_models.
inline std::string modelsDir() {
  const char* dir = std::getenv("DIVNAV_BENCH_MODELS");
  return dir != nullptr ? dir : "build/bench_models";
}

/// The model of `card` through `load` (models::loadDetector, loadPatchEncoder, ...); nullptr with
/// the benchmark skipped when the card is missing ("no CARD: run `how_to_make`") or does not load.
template <class Model>
std::unique_ptr<Model> loadCard(benchmark::State& state, const std::string& card,
                                const std::string& how_to_make,
                                Expected<std::unique_ptr<Model>> (*load)(const std::string&)) {
  if (!std::filesystem::exists(card)) {
    state.SkipWithError(("no " + card + ": run " + how_to_make).c_str());
    return nullptr;
  }
  auto model = load(card);
  if (!model) {
    state.SkipWithError(model.status().toString().c_str());
    return nullptr;
  }
  return std::move(*model);
}

/// The benchmark's loop: `step()` once per iteration, `result.data()` kept from being optimised
/// away; the first error skips the benchmark (false).
template <class Step, class Result>
bool timeSteps(benchmark::State& state, Step step, Result& result) {
  for (auto _ : state) {
    const Status s = step();
    if (!s) {
      state.SkipWithError(s.toString().c_str());
      return false;
    }
    benchmark::DoNotOptimize(result.data());
  }
  return true;
}

}  // namespace divnav::bench
