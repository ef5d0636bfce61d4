#pragma once
/// @file map_tile.hpp
/// A square block of map cells, allocated the first time any of its cells is touched. Data only
/// (house style: layers are plain contiguous buffers; the algorithms are elsewhere).

#include <cstdint>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/grid_geometry.hpp"
#include "divnav/map/map_config.hpp"

namespace divnav {

struct MapTile {
  int tile_x = 0;  ///< Tile column: cells ix in [tile_x * T, (tile_x + 1) * T).
  int tile_y = 0;  ///< Tile row.
  /// Per cell (T*T, row-major within the tile: (iy % T) * T + ix % T):
  std::vector<float> precision;             ///< c: precision of the mean feature (variance = 1/c).
  std::vector<float> checked_precision;     ///< c_chk: like c, reset to 0 at every new query.
  std::vector<float> obstacle;              ///< O: fused obstacle value in [0, 1].
  std::vector<std::uint64_t> cell_version;  ///< Map generation of the cell's last F or c change.
  /// T*T*f features, cell-major (f contiguous per cell); exactly one of the two is non-empty.
  std::vector<float> features_f32;
  std::vector<std::uint16_t> features_f16;
  std::uint64_t version = 0;  ///< Generation of the tile's last change of any layer.
};

/// Whether `tile` can be a tile of a map with `config`: coordinates inside the map's tile grid
/// (kOutOfRange otherwise) and arrays of the map's tile size, feature dim and storage
/// (kSizeMismatch otherwise). The one check of a tile from elsewhere (BeliefMap::putTile, the
/// query stage's replica).
Status checkTileShape(const MapTile& tile, const BeliefMapConfig& config);

/// Calls fn(local, ix, iy) for every cell of `tile` that lies inside the grid (edge tiles may stick
/// out of it), with local = (iy % T) * T + ix % T and T = tile_size_cells.
template <typename Fn>
void forEachTileCell(const MapTile& tile, int tile_size_cells, const GridGeometry& grid, Fn&& fn) {
  const int t = tile_size_cells;
  for (int ly = 0; ly < t; ++ly) {
    const int iy = tile.tile_y * t + ly;
    if (iy >= grid.size_y) break;
    for (int lx = 0; lx < t; ++lx) {
      const int ix = tile.tile_x * t + lx;
      if (ix >= grid.size_x) break;
      fn(ly * t + lx, ix, iy);
    }
  }
}

}  // namespace divnav
