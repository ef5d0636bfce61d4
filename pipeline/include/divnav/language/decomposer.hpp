#pragma once
/// @file decomposer.hpp
/// Interface of a decomposer: natural-language instruction -> Decomposition (paper III-C).

#include <string_view>

#include "divnav/core/status.hpp"
#include "divnav/language/decomposition.hpp"

namespace divnav {

class Decomposer {
 public:
  virtual ~Decomposer() = default;
  /// Decomposes an untrusted instruction (it is sanitised first). Errors: kInvalidArgument for an
  /// instruction that is malformed, too long or names no target. May block (an LVLM backend);
  /// thread safety is stated by each implementation.
  virtual Expected<Decomposition> decompose(std::string_view instruction) = 0;
};

}  // namespace divnav
