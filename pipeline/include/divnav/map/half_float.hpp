#pragma once
/// @file half_float.hpp
/// IEEE 754 binary16 <-> float conversion (round to nearest even), portable. Used for the optional
/// float16 feature storage; uses the F16C instructions when the compiler targets them.

#include <cstddef>
#include <cstdint>

namespace divnav {

std::uint16_t floatToHalf(float value) noexcept;
float halfToFloat(std::uint16_t bits) noexcept;

/// Converts n values; dst and src must not overlap.
void floatToHalf(const float* src, std::uint16_t* dst, std::size_t n) noexcept;
void halfToFloat(const std::uint16_t* src, float* dst, std::size_t n) noexcept;

}  // namespace divnav
