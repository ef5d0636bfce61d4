#pragma once
/// @file hash_uniform.hpp
/// A stateless, platform-independent pseudo-random float in [-1, 1) from a 64-bit key (splitmix64
/// finaliser): fixed projections, test data, anything that must be the same on every machine.

#include <cstdint>

namespace divnav {

inline float hashUniform(std::uint64_t key) noexcept {
  std::uint64_t z = key + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<float>(static_cast<double>(z >> 11) / 9007199254740992.0 * 2.0 - 1.0);
}

}  // namespace divnav
