#pragma once
/// @file validator.hpp
/// Validation of a candidate against the original instruction (paper section III-E, step V).

#include <string>

#include "divnav/core/status.hpp"
#include "divnav/language/decomposition.hpp"
#include "divnav/perception/detector.hpp"
#include "divnav/perception/encoder_input.hpp"

namespace divnav {

struct ValidationRequest {
  EncoderInput image;       ///< The camera frame at the candidate (labels only in simulation).
  PixelBox box;             ///< The detection box that triggered validation.
  std::string instruction;  ///< The original instruction L.
  Decomposition decomposition;
};

struct ValidationResult {
  bool primary_present = false;   ///< (1) the primary target is in the image.
  bool constraint_holds = false;  ///< (2) the original spatial constraint is satisfied.
  std::string reason;             ///< The model's (or simulator's) explanation.
  bool confirmed() const { return primary_present && constraint_holds; }
};

class Validator {
 public:
  virtual ~Validator() = default;
  /// Blocking call; stages run it off the fixed-rate threads. NOT thread safe unless stated.
  virtual Expected<ValidationResult> validate(const ValidationRequest& request) = 0;
};

}  // namespace divnav
