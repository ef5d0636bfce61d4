#pragma once
/// @file bit_packing.hpp
/// 0/1 layers packed 8 cells a byte for the wire (ExplorationLayers PACK_BITS): cell i is bit
/// i % 8 (least significant first) of byte i / 8, padding bits of the last byte 0. The fast
/// kernels work on 8 cells at once; the *Reference functions are the cell-by-cell definitions
/// they are tested against (test/unit/bridge/bit_packing_test.cpp: equal on every size and
/// pattern).

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace divnav::bridge {

/// Bytes that `cells` cells pack into.
constexpr std::size_t packedBytes(std::size_t cells) noexcept { return (cells + 7) / 8; }

/// Cell by cell: packs `cells` (values 0 or 1) into `bits` (packedBytes(cells.size()) bytes).
/// Returns false, with `bits` unspecified, if a cell is neither 0 nor 1.
inline bool packBitsReference(std::span<const std::uint8_t> cells, std::span<std::uint8_t> bits) {
  for (std::size_t b = 0; b < bits.size(); ++b) bits[b] = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] > 1) return false;
    bits[i / 8] = static_cast<std::uint8_t>(bits[i / 8] | (cells[i] << (i % 8)));
  }
  return true;
}

/// Cell by cell: unpacks `cells.size()` cells from `bits`.
inline void unpackBitsReference(std::span<const std::uint8_t> bits, std::span<std::uint8_t> cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i] = (bits[i / 8] >> (i % 8)) & 1u;
}

/// packBitsReference, 8 cells a step: eight 0/1 bytes read as one little-endian word w hold cell
/// k at bit 8k; w * 0x0102040810204080 puts cell k at bit 56 + k and every other partial product
/// at a distinct bit below 56 (so there are no carries), and the top byte is the packed byte.
inline bool packBits(std::span<const std::uint8_t> cells, std::span<std::uint8_t> bits) {
  constexpr std::uint64_t kLowBits = 0x0101010101010101ull;
  constexpr std::uint64_t kGather = 0x0102040810204080ull;
  const std::size_t whole = cells.size() / 8;
  std::uint64_t other = 0;
  for (std::size_t b = 0; b < whole; ++b) {
    std::uint64_t w;
    std::memcpy(&w, cells.data() + 8 * b, 8);
    if constexpr (std::endian::native == std::endian::big) w = __builtin_bswap64(w);
    other |= w & ~kLowBits;
    bits[b] = static_cast<std::uint8_t>((w * kGather) >> 56);
  }
  if (other != 0) return false;
  if (whole < bits.size()) {
    return packBitsReference(cells.subspan(8 * whole), bits.subspan(whole));
  }
  return true;
}

/// unpackBitsReference, a byte a step through a 256-entry table of 8-cell patterns.
inline void unpackBits(std::span<const std::uint8_t> bits, std::span<std::uint8_t> cells) {
  static constexpr std::array<std::array<std::uint8_t, 8>, 256> kCells = [] {
    std::array<std::array<std::uint8_t, 8>, 256> t{};
    for (unsigned v = 0; v < 256; ++v) {
      for (unsigned k = 0; k < 8; ++k) t[v][k] = static_cast<std::uint8_t>((v >> k) & 1u);
    }
    return t;
  }();
  const std::size_t whole = cells.size() / 8;
  for (std::size_t b = 0; b < whole; ++b)
    std::memcpy(cells.data() + 8 * b, kCells[bits[b]].data(), 8);
  if (whole * 8 < cells.size()) unpackBitsReference(bits.subspan(whole), cells.subspan(8 * whole));
}

}  // namespace divnav::bridge
