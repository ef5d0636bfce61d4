#pragma once
/// @file sliding_window_extremum.hpp
/// 2D min / max filters over a square window, clipped at the image border (equivalent to padding
/// with +inf for min, -inf for max): the depth min-pool and gradient max-pool of the pixel weights.
/// van Herk / Gil-Werman: 3 comparisons per pixel per pass whatever the window size; the vertical
/// pass works on whole rows so it vectorises. No allocation once the scratch is sized.

#include <vector>

namespace divnav {

struct SlidingWindowScratch {
  std::vector<float> padded;  ///< One padded row or the padded image (vertical pass).
  std::vector<float> prefix;
  std::vector<float> suffix;
  std::vector<float> horizontal;  ///< Result of the horizontal pass.
};

enum class Extremum { kMin, kMax };

/// out[v][u] = min (or max) of in over [u - r, u + r] x [v - r, v + r] inside the image, r =
/// window/2.
/// @param in, out width * height floats, row-major; may not alias. @pre window odd, >= 1.
void slidingWindowExtremum(const float* in, int width, int height, int window, Extremum op,
                           SlidingWindowScratch& scratch, float* out);

/// Plain-loop reference (window^2 comparisons per pixel).
void slidingWindowExtremumReference(const float* in, int width, int height, int window, Extremum op,
                                    float* out);

}  // namespace divnav
