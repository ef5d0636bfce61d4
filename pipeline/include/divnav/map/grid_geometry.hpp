#pragma once
/// @file grid_geometry.hpp
/// The 2D map grid: cell size, extent, and the world <-> cell conversions (docs/conventions.md).
///
/// Cell (ix, iy) covers world x in [(ix - size_x/2) * cell, (ix - size_x/2 + 1) * cell), likewise
/// y; so world (0, 0) is the corner shared by cells (size_x/2 - 1 .. size_x/2, ...) and the map
/// spans
/// [-size_x/2 * cell, +size_x/2 * cell) (OneMap: cell = floor(xy / cell_size) + n/2).
/// Linear index = iy * size_x + ix (row-major, rows along y).

#include <cmath>
#include <cstdint>
#include <optional>

namespace divnav {

struct CellIndex {
  int ix = 0;
  int iy = 0;
  bool operator==(const CellIndex&) const = default;
};

struct GridGeometry {
  int size_x = 600;          ///< Cells along world x.
  int size_y = 600;          ///< Cells along world y.
  double cell_size_m = 0.1;  ///< Edge length of a square cell.

  std::int64_t cellCount() const noexcept {
    return static_cast<std::int64_t>(size_x) * static_cast<std::int64_t>(size_y);
  }
  bool contains(CellIndex c) const noexcept {
    return c.ix >= 0 && c.iy >= 0 && c.ix < size_x && c.iy < size_y;
  }
  std::int32_t linear(CellIndex c) const noexcept { return c.iy * size_x + c.ix; }
  CellIndex fromLinear(std::int32_t index) const noexcept {
    return {index % size_x, index / size_x};
  }
  /// The cell containing world point (x_m, y_m), or nullopt if it is outside the map or not finite
  /// (no UB on NaN/huge values: checked before the integer conversion).
  std::optional<CellIndex> cellAt(double x_m, double y_m) const noexcept {
    const double fx = std::floor(x_m / cell_size_m) + size_x / 2;
    const double fy = std::floor(y_m / cell_size_m) + size_y / 2;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < size_x && fy < size_y)) return std::nullopt;
    return CellIndex{static_cast<int>(fx), static_cast<int>(fy)};
  }
  /// World x of the centre of column ix.
  double centerX(int ix) const noexcept { return (ix - size_x / 2 + 0.5) * cell_size_m; }
  double centerY(int iy) const noexcept { return (iy - size_y / 2 + 0.5) * cell_size_m; }
};

}  // namespace divnav
