#include "divnav/map/map_tile.hpp"

namespace divnav {

Status checkTileShape(const MapTile& in, const BeliefMapConfig& config) {
  const int t = config.tile_size_cells;
  if (in.tile_x < 0 || in.tile_y < 0 || in.tile_x >= config.tilesX() ||
      in.tile_y >= config.tilesY()) {
    return {ErrorCode::kOutOfRange, "tile coordinates outside the map"};
  }
  const std::size_t n = static_cast<std::size_t>(t) * t;
  const std::size_t nf = n * config.feature_dim;
  const bool half = config.storage == FeatureStorage::kFloat16;
  if (in.precision.size() != n || in.checked_precision.size() != n || in.obstacle.size() != n ||
      (half ? in.features_f16.size() != nf || !in.features_f32.empty()
            : in.features_f32.size() != nf || !in.features_f16.empty())) {
    return {ErrorCode::kSizeMismatch, "tile arrays do not match this map's tile size/dim/storage"};
  }
  return Status::ok();
}

}  // namespace divnav
