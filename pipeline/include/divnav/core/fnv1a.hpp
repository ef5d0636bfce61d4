#pragma once
/// @file fnv1a.hpp
/// FNV-1a, 64 bit: a stable, platform-independent hash of bytes (checksums of checkpoint files,
/// config digests, host ids, seeds). Not for security. Chain calls with `h` to hash pieces.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace divnav {

inline constexpr std::uint64_t kFnv1aOffset = 1469598103934665603ull;

inline std::uint64_t fnv1a64(const void* data, std::size_t n,
                             std::uint64_t h = kFnv1aOffset) noexcept {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

inline std::uint64_t fnv1a64(std::string_view text, std::uint64_t h = kFnv1aOffset) noexcept {
  return fnv1a64(text.data(), text.size(), h);
}

}  // namespace divnav
