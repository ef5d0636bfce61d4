#include "divnav/map/exploration_layers.hpp"

#include <algorithm>

namespace divnav {

int navigableKernelCells(double agent_radius_m, double cell_size_m) {
  const int k = static_cast<int>(agent_radius_m / cell_size_m);
  return k + (k % 2 == 0 ? 1 : 0);
}

void computeExplorationLayers(const BeliefMap& map, ExplorationLayers& out) {
  ExplorationScratch scratch;
  computeExplorationLayers(map, out, scratch);
}

void computeExplorationLayers(const BeliefMap& map, ExplorationLayers& out,
                              ExplorationScratch& scratch) {
  const auto& g = map.grid();
  const std::size_t n = static_cast<std::size_t>(g.cellCount());
  out.size_x = g.size_x;
  out.size_y = g.size_y;
  for (auto* layer : {&out.observed, &out.explored, &out.checked, &out.occupied}) {
    layer->assign(n, 0);
  }
  for (int index : map.allocatedTiles()) {
    const MapTile& tile = *map.tileByIndex(index);
    forEachTileCell(tile, map.config().tile_size_cells, g, [&](int local, int ix, int iy) {
      const std::size_t linear = static_cast<std::size_t>(iy) * g.size_x + ix;
      out.observed[linear] = map.isObserved(tile.precision[local]);
      out.explored[linear] = map.isExplored(tile.precision[local]);
      out.checked[linear] = map.isChecked(tile.checked_precision[local]);
      out.occupied[linear] = map.isOccupied(tile.obstacle[local]);
    });
  }
  // Dilation by a k x k square clipped at the border (= OpenCV's dilate with its default border),
  // as a separable max filter on 0/1 floats: exact, and no allocation once the scratch is sized.
  const int k = navigableKernelCells(map.config().agent_radius_m, g.cell_size_m);
  scratch.occupied.resize(n);
  scratch.dilated.resize(n);
  for (std::size_t i = 0; i < n; ++i) scratch.occupied[i] = out.occupied[i] ? 1.0f : 0.0f;
  slidingWindowExtremum(scratch.occupied.data(), g.size_x, g.size_y, k, Extremum::kMax,
                        scratch.window, scratch.dilated.data());
  out.navigable.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.navigable[i] = scratch.dilated[i] > 0.0f ? 0 : 1;
}

}  // namespace divnav
