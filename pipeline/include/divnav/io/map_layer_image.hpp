#pragma once
/// @file map_layer_image.hpp
/// Image files of map layers: float32 TIFF (exact values), 0/1 mask PNG and false-colour PNG.
///
/// Grid convention (the map's): a layer of size_x * size_y cells is stored row-major with cell
/// (ix, iy) at index iy * size_x + ix, where ix grows with world x and iy grows with world y.
/// Images are written with world +y UP and +x to the right: image column = ix and image row 0 is
/// the largest iy (row r holds iy = size_y - 1 - r), i.e. the grid is flipped vertically on
/// writing and flipped back by the readers here. One pixel per cell unless stated.
///
/// All functions are thread safe (they share no state); writing the same path from two threads
/// at once is the caller's problem. Bad arguments give an error Status and write nothing.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::io {

/// A rectangle of cells [x0, x0 + size_x) x [y0, y0 + size_y) in grid indices.
struct GridBox {
  int x0 = 0;
  int y0 = 0;
  int size_x = 0;
  int size_y = 0;
  bool empty() const noexcept { return size_x <= 0 || size_y <= 0; }
};

/// Smallest box holding every cell whose mask value is non-zero, grown by margin_cells on each
/// side and clipped to the grid. An empty box (size 0) when no cell is set or arguments are bad
/// (null mask, non-positive size, negative margin).
/// @param mask size_x * size_y values in the grid convention.
GridBox boundingBoxOfMask(const std::uint8_t* mask, int size_x, int size_y, int margin_cells);

/// The cells of `box` copied out of a size_x * size_y grid, as a box.size_x * box.size_y grid in
/// the same convention (the cell (ix, iy) of the crop is (box.x0 + ix, box.y0 + iy) of the grid).
/// kInvalidArgument for a null grid, an empty box or a box not inside the grid.
/// Instantiated for float and std::uint8_t.
template <typename T>
Expected<std::vector<T>> cropToBoundingBox(const T* values, int size_x, int size_y,
                                           const GridBox& box);

/// Writes a single-channel float32 TIFF holding `values` exactly (NaN and inf included).
/// @param values size_x * size_y floats in the grid convention.
/// Errors: kInvalidArgument (null, non-positive size, path without .tif/.tiff extension),
/// kIo (folder missing or the write failed).
Status writeFloatGridTiff(const std::filesystem::path& path, const float* values, int size_x,
                          int size_y);

/// A layer read back from disk, in the grid convention.
template <typename T>
struct GridImage {
  int size_x = 0;
  int size_y = 0;
  std::vector<T> values;  ///< size_x * size_y, index iy * size_x + ix.
};

/// Reads a file written by writeFloatGridTiff (undoing the vertical flip). kIo if unreadable,
/// kParse if it is not single-channel float32.
Expected<GridImage<float>> readFloatGridTiff(const std::filesystem::path& path);

/// Writes a binary mask as an 8-bit grey PNG: 0 -> black (0), 1 -> white (255).
/// @param mask01 size_x * size_y values, each 0 or 1 (anything else is kInvalidArgument).
Status writeMaskPng(const std::filesystem::path& path, const std::uint8_t* mask01, int size_x,
                    int size_y);

/// Reads a mask PNG back as 0/1 (pixel >= 128 -> 1), undoing the vertical flip.
Expected<GridImage<std::uint8_t>> readMaskPng(const std::filesystem::path& path);

enum class ColourMap {
  kTurbo,    ///< OpenCV COLORMAP_TURBO: dark blue (low) - green - yellow - dark red (high).
  kViridis,  ///< OpenCV COLORMAP_VIRIDIS: dark purple (low) - teal - yellow (high).
};

struct FalseColourOptions {
  ColourMap colour_map = ColourMap::kTurbo;
  /// false: the range is [min, max] of the valid finite cells. true: [range_min, range_max],
  /// values outside are clamped.
  bool fixed_range = false;
  float range_min = 0.0f;
  float range_max = 1.0f;
  /// Each cell becomes a square of this many pixels (1..64).
  int pixels_per_cell = 1;
  /// Adds a panel to the right of the map: the colour scale from low (bottom) to high (top) with
  /// the range's end values written beside it. The image is at least 120 px tall then.
  bool colour_bar = true;
  /// Colour of cells that are not valid (mask 0, or a non-finite value), R, G, B.
  std::array<std::uint8_t, 3> unknown_rgb = {128, 128, 128};
};

/// Writes a false-colour PNG of a float grid. A valid value v maps to colour-map index
/// round(255 * (v - lo) / (hi - lo)) (index 128 when hi == lo); invalid cells get unknown_rgb.
/// @param values size_x * size_y floats in the grid convention.
/// @param valid_mask size_x * size_y bytes (non-zero = valid), or null for "every finite cell".
/// Errors: kInvalidArgument (null values, bad size or options, fixed range with hi < lo or
/// non-finite ends), kIo.
Status writeFalseColourPng(const std::filesystem::path& path, const float* values, int size_x,
                           int size_y, const std::uint8_t* valid_mask,
                           const FalseColourOptions& options = {});

/// The R, G, B colour a colour-map index 0..255 gets in writeFalseColourPng.
std::array<std::uint8_t, 3> colourMapRgb(ColourMap map, std::uint8_t index);

}  // namespace divnav::io
