// SIMULATION ONLY: seeded, platform-independent random numbers for the built-in simulator.
#include "divnav/sim/sim_random.hpp"

#include <cmath>

#include "divnav/core/fnv1a.hpp"

namespace divnav::sim {

std::uint64_t fnv1a64(std::string_view text) noexcept { return divnav::fnv1a64(text); }

std::uint64_t splitMix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint64_t deriveSeed(std::uint64_t seed, std::string_view tag) noexcept {
  return splitMix64(splitMix64(seed) ^ fnv1a64(tag));
}

int SimRandom::uniformInt(int lo, int hi) {
  if (hi <= lo) return lo;
  const double range = static_cast<double>(hi) - static_cast<double>(lo) + 1.0;
  // floor(u * range) with u in [0, 1) and 53-bit resolution: exact enough for int ranges.
  const auto offset = static_cast<std::int64_t>(uniform01() * range);
  return static_cast<int>(lo + offset > hi ? hi : lo + offset);
}

std::size_t SimRandom::index(std::size_t size) {
  if (size <= 1) return 0;
  const auto i = static_cast<std::size_t>(uniform01() * static_cast<double>(size));
  return i < size ? i : size - 1;
}

double SimRandom::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // u1 in (0, 1] so the log is finite.
  const double u1 = 1.0 - uniform01();
  const double u2 = uniform01();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * M_PI * u2;
  spare_ = r * std::sin(angle);
  has_spare_ = true;
  return r * std::cos(angle);
}

}  // namespace divnav::sim
