#pragma once
/// @file encoder_input.hpp
/// What an image encoder or detector is given for one camera frame.

#include "divnav/core/rgb_image.hpp"

namespace divnav {

/// A real encoder reads `rgb`. The simulated encoder and detector read `labels` (simulation only);
/// a real encoder must ignore `labels` and work when it is empty.
struct EncoderInput {
  RgbImageView rgb;
  LabelImageView labels;  ///< Empty (nullptr) outside simulation.
};

}  // namespace divnav
