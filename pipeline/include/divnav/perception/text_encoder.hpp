#pragma once
/// @file text_encoder.hpp
/// Interface of a text encoder whose embeddings live in the same space as the patch embeddings
/// (CLIP text tower on a real robot; the simulated vision-language space in simulation).

#include <span>
#include <string_view>

#include "divnav/core/status.hpp"

namespace divnav {

class TextEncoder {
 public:
  virtual ~TextEncoder() = default;
  /// Feature dimension f of the embeddings.
  virtual int dim() const noexcept = 0;
  /// Writes the unit-norm embedding of `text` (a short object or place phrase, e.g. "towel")
  /// into `out` (size dim()). NOT thread safe unless the implementation says so.
  virtual Status encode(std::string_view text, std::span<float> out) = 0;
};

}  // namespace divnav
