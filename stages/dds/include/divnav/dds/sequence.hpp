#pragma once
/// @file sequence.hpp
/// idlc sequences (struct { _maximum, _length, _buffer, _release }) without copies: a read-only
/// view of the elements, and lending caller memory to a sample about to be written. Pure
/// functions on caller data (thread safe as the data is).

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace divnav::dds {

/// Read-only view of a sequence's current elements (empty for a null buffer).
template <typename Seq>
auto view(const Seq& seq) noexcept {
  using Element = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<const Element>(seq._buffer, seq._buffer == nullptr ? 0 : seq._length);
}

/// Points `seq` at `count` elements of caller memory without copying (_release = false: Cyclone
/// only reads it on write and never frees or reallocates it). The memory must outlive every
/// write of the sample, and the sample must not be taken into (a take may reallocate a sequence
/// that is too small). Element and the sequence's type must have one size (e.g. a float16 as
/// std::uint16_t).
template <typename Seq, typename Element>
void lend(Seq& seq, const Element* data, std::size_t count) noexcept {
  using Target = std::remove_pointer_t<decltype(seq._buffer)>;
  static_assert(sizeof(Target) == sizeof(Element));
  seq._buffer = reinterpret_cast<Target*>(const_cast<Element*>(data));
  seq._length = static_cast<std::uint32_t>(count);
  seq._maximum = static_cast<std::uint32_t>(count);
  seq._release = false;
}

/// lend() of a whole vector.
template <typename Seq, typename V>
void lend(Seq& seq, const std::vector<V>& v) noexcept {
  lend(seq, v.data(), v.size());
}

}  // namespace divnav::dds
