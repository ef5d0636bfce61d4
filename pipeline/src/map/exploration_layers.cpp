#include "divnav/map/exploration_layers.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace divnav {

int navigableKernelCells(double agent_radius_m, double cell_size_m) {
  const int k = static_cast<int>(agent_radius_m / cell_size_m);
  return k + (k % 2 == 0 ? 1 : 0);
}

void computeExplorationLayers(const BeliefMap& map, ExplorationLayers& out) {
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
  const int k = navigableKernelCells(map.config().agent_radius_m, g.cell_size_m);
  const cv::Mat occupied(g.size_y, g.size_x, CV_8U, out.occupied.data());
  cv::Mat dilated;
  cv::dilate(occupied, dilated, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  out.navigable.resize(n);
  const std::uint8_t* d = dilated.ptr<std::uint8_t>(0);
  for (std::size_t i = 0; i < n; ++i) out.navigable[i] = d[i] ? 0 : 1;
}

}  // namespace divnav
