#pragma once
/// @file sim_random.hpp
/// SIMULATION ONLY. The simulator's seeded random numbers, reproducible on every platform.
///
/// std::mt19937_64's output sequence is fixed by the C++ standard, but the std::*_distribution
/// mappings are not (libstdc++ and libc++ differ). All mappings from raw 64-bit words to numbers
/// are therefore written out here.

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

namespace divnav::sim {

/// FNV-1a 64-bit hash of a string (stable across platforms and runs).
std::uint64_t fnv1a64(std::string_view text) noexcept;

/// SplitMix64 finaliser: a well-mixed 64-bit function of x.
std::uint64_t splitMix64(std::uint64_t x) noexcept;

/// A seed for an independent stream named `tag` derived from `seed` (e.g. "layout", "render").
std::uint64_t deriveSeed(std::uint64_t seed, std::string_view tag) noexcept;

/// Seeded generator. NOT thread safe (one per thread / per user).
class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t nextU64() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Uniform integer in [lo, hi] (inclusive). Returns lo if hi < lo.
  int uniformInt(int lo, int hi);
  /// True with probability p (p <= 0: never, p >= 1: always).
  bool bernoulli(double p) { return uniform01() < p; }
  /// Standard normal (Box-Muller, polar form avoided so the number of draws per call is fixed).
  double gaussian();
  /// Uniformly chosen index into a container of `size` elements (size > 0).
  std::size_t index(std::size_t size);
  /// Fisher-Yates shuffle with this generator.
  template <typename T>
  void shuffle(std::vector<T>& items) {
    for (std::size_t i = items.size(); i > 1; --i) {
      const std::size_t j = index(i);
      std::swap(items[i - 1], items[j]);
    }
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace divnav::sim
