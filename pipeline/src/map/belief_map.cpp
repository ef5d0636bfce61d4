#include "divnav/map/belief_map.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "divnav/map/half_float.hpp"

namespace divnav {

Expected<BeliefMap> BeliefMap::create(const BeliefMapConfig& config) {
  if (Status st = config.validate(); !st) return st;
  return BeliefMap(config);
}

BeliefMap::BeliefMap(const BeliefMapConfig& config) : config_(config) {
  tiles_x_ = config_.tilesX();
  tiles_y_ = config_.tilesY();
  tiles_.resize(static_cast<std::size_t>(tiles_x_) * tiles_y_);
  scratch_.resize(config_.feature_dim);
  cell_mark_.assign(static_cast<std::size_t>(config_.grid.cellCount()), 0);
}

const MapTile* BeliefMap::tile(int tile_x, int tile_y) const noexcept {
  if (tile_x < 0 || tile_y < 0 || tile_x >= tiles_x_ || tile_y >= tiles_y_) return nullptr;
  return tiles_[static_cast<std::size_t>(tile_y) * tiles_x_ + tile_x].get();
}

MapTile& BeliefMap::ensureTile(int tile_x, int tile_y) {
  const int index = tile_y * tiles_x_ + tile_x;
  auto& slot = tiles_[index];
  if (!slot) {
    slot = std::make_unique<MapTile>();
    const std::size_t n = cellsPerTile();
    slot->tile_x = tile_x;
    slot->tile_y = tile_y;
    slot->precision.assign(n, 0.0f);
    slot->checked_precision.assign(n, 0.0f);
    slot->obstacle.assign(n, 0.0f);
    slot->cell_version.assign(n, 0);
    if (config_.storage == FeatureStorage::kFloat16) {
      slot->features_f16.assign(n * config_.feature_dim, 0);
    } else {
      slot->features_f32.assign(n * config_.feature_dim, 0.0f);
    }
    allocated_.push_back(index);
  }
  return *slot;
}

Status BeliefMap::integrate(const CellMeasurements& m) {
  const std::size_t n = m.size();
  const int f = config_.feature_dim;
  if (m.feature_dim != f) {
    return {ErrorCode::kSizeMismatch, "measurement feature_dim " + std::to_string(m.feature_dim) +
                                          " differs from the map's " + std::to_string(f)};
  }
  if (m.precision.size() != n || m.obstacle.size() != n || m.obstacle_weight.size() != n ||
      m.features.size() != n * static_cast<std::size_t>(f)) {
    return {ErrorCode::kSizeMismatch, "measurement arrays disagree in length"};
  }
  // Validate everything before touching the map: a rejected frame changes nothing.
  const std::int64_t cells = config_.grid.cellCount();
  // Range and duplicate check with a grid-sized marker array (no allocation per frame).
  Status index_status = Status::ok();
  std::size_t marked = 0;
  for (; marked < n; ++marked) {
    const std::int32_t index = m.cell_index[marked];
    if (index < 0 || index >= cells) {
      index_status = {ErrorCode::kOutOfRange,
                      "measurement cell index " + std::to_string(index) + " outside the grid"};
      break;
    }
    if (cell_mark_[index]) {
      index_status = {ErrorCode::kInvalidArgument,
                      "measurement repeats cell index " + std::to_string(index)};
      break;
    }
    cell_mark_[index] = 1;
  }
  for (std::size_t i = 0; i < marked; ++i) cell_mark_[m.cell_index[i]] = 0;
  if (!index_status.isOk()) return index_status;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(m.precision[i]) || m.precision[i] < 0.0f ||
        !std::isfinite(m.obstacle_weight[i]) || m.obstacle_weight[i] < 0.0f ||
        !std::isfinite(m.obstacle[i]) || m.obstacle[i] < 0.0f || m.obstacle[i] > 1.0f) {
      return {ErrorCode::kNonFinite,
              "measurement of cell " + std::to_string(m.cell_index[i]) +
                  " has a non-finite or out-of-range precision/obstacle value"};
    }
  }
  for (float v : m.features) {
    if (!std::isfinite(v)) return {ErrorCode::kNonFinite, "measurement feature is not finite"};
  }

  ++generation_;
  const int t = config_.tile_size_cells;
  const bool half = config_.storage == FeatureStorage::kFloat16;
  for (std::size_t i = 0; i < n; ++i) {
    const CellIndex c = config_.grid.fromLinear(m.cell_index[i]);
    MapTile& tile = ensureTile(c.ix / t, c.iy / t);
    const int local = (c.iy % t) * t + (c.ix % t);
    const float c_old = tile.precision[local];
    const float c_new = m.precision[i];
    const float w_obs = m.obstacle_weight[i];
    if (w_obs > 0.0f) {
      const float denom = c_old + w_obs;
      tile.obstacle[local] = (c_old * tile.obstacle[local] + w_obs * m.obstacle[i]) / denom;
    }
    if (c_new > 0.0f) {
      const float c_sum = c_old + c_new;
      const float w_old = c_old / c_sum;
      const float w_new = c_new / c_sum;
      const float* f_new = m.features.data() + i * f;
      if (half) {
        std::uint16_t* dst = tile.features_f16.data() + static_cast<std::size_t>(local) * f;
        halfToFloat(dst, scratch_.data(), f);
        for (int k = 0; k < f; ++k) scratch_[k] = scratch_[k] * w_old + f_new[k] * w_new;
        floatToHalf(scratch_.data(), dst, f);
      } else {
        float* dst = tile.features_f32.data() + static_cast<std::size_t>(local) * f;
        for (int k = 0; k < f; ++k) dst[k] = dst[k] * w_old + f_new[k] * w_new;
      }
      tile.precision[local] = c_sum;
      tile.checked_precision[local] += c_new;
      tile.cell_version[local] = generation_;
    }
    tile.version = generation_;
  }
  return Status::ok();
}

Status BeliefMap::addFootprintBonus(double x_m, double y_m, double half_size_m, float bonus) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(half_size_m) ||
      !std::isfinite(bonus) || half_size_m < 0.0 || bonus < 0.0f) {
    return {ErrorCode::kInvalidArgument, "footprint bonus needs finite, non-negative values"};
  }
  const auto& g = config_.grid;
  const double cs = g.cell_size_m;
  const double h = std::nearbyint(half_size_m / cs);
  // OneMap's metric_to_px: int(x / cell + centre + 1e-9).
  const double px = std::floor(x_m / cs + g.size_x / 2 + 1e-9);
  const double py = std::floor(y_m / cs + g.size_y / 2 + 1e-9);
  const int x0 = static_cast<int>(std::clamp(px - h, 0.0, static_cast<double>(g.size_x)));
  const int x1 = static_cast<int>(std::clamp(px + h, 0.0, static_cast<double>(g.size_x)));
  const int y0 = static_cast<int>(std::clamp(py - h, 0.0, static_cast<double>(g.size_y)));
  const int y1 = static_cast<int>(std::clamp(py + h, 0.0, static_cast<double>(g.size_y)));
  if (x0 >= x1 || y0 >= y1) return Status::ok();
  ++generation_;
  const int t = config_.tile_size_cells;
  for (int iy = y0; iy < y1; ++iy) {
    for (int ix = x0; ix < x1; ++ix) {
      MapTile& tile = ensureTile(ix / t, iy / t);
      const int local = (iy % t) * t + (ix % t);
      tile.precision[local] += bonus;
      tile.checked_precision[local] += bonus;
      tile.cell_version[local] = generation_;
      tile.version = generation_;
    }
  }
  return Status::ok();
}

void BeliefMap::resetChecked() {
  ++generation_;
  for (int index : allocated_) {
    MapTile& tile = *tiles_[index];
    std::fill(tile.checked_precision.begin(), tile.checked_precision.end(), 0.0f);
    tile.version = generation_;
  }
}

namespace {
template <typename Layer>
float cellValue(const BeliefMap& map, CellIndex c, Layer layer) {
  if (!map.grid().contains(c)) return 0.0f;
  const int t = map.config().tile_size_cells;
  const MapTile* tile = map.tile(c.ix / t, c.iy / t);
  if (tile == nullptr) return 0.0f;
  return (tile->*layer)[(c.iy % t) * t + (c.ix % t)];
}
}  // namespace

float BeliefMap::precision(CellIndex c) const noexcept {
  return cellValue(*this, c, &MapTile::precision);
}
float BeliefMap::checkedPrecision(CellIndex c) const noexcept {
  return cellValue(*this, c, &MapTile::checked_precision);
}
float BeliefMap::obstacle(CellIndex c) const noexcept {
  return cellValue(*this, c, &MapTile::obstacle);
}

void BeliefMap::feature(CellIndex c, std::span<float> out) const noexcept {
  std::fill(out.begin(), out.end(), 0.0f);
  if (!grid().contains(c) || out.size() != static_cast<std::size_t>(featureDim())) return;
  const int t = config_.tile_size_cells;
  const MapTile* tl = tile(c.ix / t, c.iy / t);
  if (tl == nullptr) return;
  const std::size_t offset = static_cast<std::size_t>((c.iy % t) * t + (c.ix % t)) * featureDim();
  if (!tl->features_f16.empty()) {
    halfToFloat(tl->features_f16.data() + offset, out.data(), out.size());
  } else {
    std::copy_n(tl->features_f32.data() + offset, out.size(), out.data());
  }
}

namespace {
void denseLayer(const BeliefMap& map, std::vector<float> MapTile::*layer, std::vector<float>& out) {
  const auto& g = map.grid();
  out.assign(g.cellCount(), 0.0f);
  for (int index : map.allocatedTiles()) {
    const MapTile& tile = *map.tileByIndex(index);
    const auto& values = tile.*layer;
    forEachTileCell(tile, map.config().tile_size_cells, g, [&](int local, int ix, int iy) {
      out[static_cast<std::size_t>(iy) * g.size_x + ix] = values[local];
    });
  }
}
}  // namespace

void BeliefMap::densePrecision(std::vector<float>& out) const {
  denseLayer(*this, &MapTile::precision, out);
}
void BeliefMap::denseCheckedPrecision(std::vector<float>& out) const {
  denseLayer(*this, &MapTile::checked_precision, out);
}
void BeliefMap::denseObstacle(std::vector<float>& out) const {
  denseLayer(*this, &MapTile::obstacle, out);
}

MapCounts BeliefMap::counts() const {
  MapCounts counts;
  counts.allocated_tiles = static_cast<std::int64_t>(allocated_.size());
  for (int index : allocated_) {
    const MapTile& tile = *tiles_[index];
    forEachTileCell(tile, config_.tile_size_cells, config_.grid, [&](int local, int, int) {
      counts.observed += isObserved(tile.precision[local]);
      counts.explored += isExplored(tile.precision[local]);
      counts.checked += isChecked(tile.checked_precision[local]);
      counts.occupied += isOccupied(tile.obstacle[local]);
    });
  }
  return counts;
}

std::size_t BeliefMap::memoryBytes() const noexcept {
  std::size_t bytes = tiles_.size() * sizeof(tiles_[0]);
  for (int index : allocated_) {
    const MapTile& tile = *tiles_[index];
    bytes += sizeof(MapTile) + tile.precision.capacity() * sizeof(float) * 3 +
             tile.cell_version.capacity() * sizeof(std::uint64_t) +
             tile.features_f32.capacity() * sizeof(float) +
             tile.features_f16.capacity() * sizeof(std::uint16_t);
  }
  return bytes;
}

Status BeliefMap::putTile(const MapTile& in) {
  if (Status s = checkTileShape(in, config_); !s) return s;
  ++generation_;
  MapTile& tile = ensureTile(in.tile_x, in.tile_y);
  tile.precision = in.precision;
  tile.checked_precision = in.checked_precision;
  tile.obstacle = in.obstacle;
  tile.features_f32 = in.features_f32;
  tile.features_f16 = in.features_f16;
  std::fill(tile.cell_version.begin(), tile.cell_version.end(), generation_);
  tile.version = generation_;
  return Status::ok();
}

}  // namespace divnav
