#include "divnav/query/similarity_engine.hpp"

#include <cmath>
#include <string>

#include "divnav/map/half_float.hpp"
#include "divnav/query/multi_dot.hpp"

namespace divnav {

SimilarityEngine::SimilarityEngine(const BeliefMapConfig& map_config, float alpha)
    : config_(map_config), alpha_(alpha) {
  combined_.assign(static_cast<std::size_t>(config_.grid.cellCount()), 0.0f);
  intersection_.assign(combined_.size(), 0.0f);
  scratch_.resize(config_.feature_dim);
}

Status SimilarityEngine::setQueries(std::span<const float> embeddings, int count, int blended) {
  const int f = config_.feature_dim;
  if (count < 1 || count > 64) {
    return {ErrorCode::kInvalidArgument,
            "query count must be in [1, 64], got " + std::to_string(count)};
  }
  if (blended < 0) blended = count;
  if (blended < 1 || blended > count) {
    return {ErrorCode::kInvalidArgument, "blended query count must be in [1, " +
                                             std::to_string(count) + "], got " +
                                             std::to_string(blended)};
  }
  if (embeddings.size() != static_cast<std::size_t>(count) * f) {
    return {ErrorCode::kSizeMismatch, "query embeddings have " + std::to_string(embeddings.size()) +
                                          " floats, expected " + std::to_string(count) + " x " +
                                          std::to_string(f)};
  }
  std::vector<float> normalised(embeddings.begin(), embeddings.end());
  for (int q = 0; q < count; ++q) {
    double n2 = 0.0;
    for (int k = 0; k < f; ++k) {
      const float v = normalised[static_cast<std::size_t>(q) * f + k];
      if (!std::isfinite(v)) {
        return {ErrorCode::kNonFinite, "query embedding " + std::to_string(q) + " is not finite"};
      }
      n2 += static_cast<double>(v) * v;
    }
    const double norm = std::sqrt(n2);
    if (std::abs(norm - 1.0) > 1e-3) {
      return {ErrorCode::kInvalidArgument, "query embedding " + std::to_string(q) +
                                               " is not unit norm (|q| = " + std::to_string(norm) +
                                               ")"};
    }
    for (int k = 0; k < f; ++k) {
      auto& v = normalised[static_cast<std::size_t>(q) * f + k];
      v = static_cast<float>(v / norm);
    }
  }
  queries_ = std::move(normalised);
  query_count_ = count;
  blended_count_ = blended;
  maps_.assign(count, std::vector<float>(static_cast<std::size_t>(config_.grid.cellCount()), 0.0f));
  needs_full_pass_ = true;
  return Status::ok();
}

void SimilarityEngine::computeCell(const float* feature, float precision, int linear) {
  const int f = config_.feature_dim;
  float values[64] = {};
  if (precision > 0.0f) multiDot(feature, queries_.data(), query_count_, f, values);
  for (int q = 0; q < query_count_; ++q) maps_[q][linear] = values[q];
  combined_[linear] = blendCell(values, blended_count_, alpha_);
  intersection_[linear] = blendCell(values, blended_count_, 1.0f);
}

template <typename Changed>
void SimilarityEngine::computeTile(const MapTile& tile, bool full, SimilarityUpdateStats& stats,
                                   Changed&& changed) {
  const int f = config_.feature_dim;
  const auto& g = config_.grid;
  ++stats.tiles_visited;
  const bool half = !tile.features_f16.empty();
  forEachTileCell(tile, config_.tile_size_cells, g, [&](int local, int ix, int iy) {
    if (!full && !changed(local)) return;
    const std::size_t offset = static_cast<std::size_t>(local) * f;
    const float* feature;
    if (half) {
      halfToFloat(tile.features_f16.data() + offset, scratch_.data(), f);
      feature = scratch_.data();
    } else {
      feature = tile.features_f32.data() + offset;
    }
    const int linear = iy * g.size_x + ix;
    computeCell(feature, tile.precision[local], linear);
    ++stats.cells_recomputed;
    if (!full) changed_cells_.push_back(linear);
  });
}

SimilarityUpdateStats SimilarityEngine::update(const BeliefMap& map) {
  SimilarityUpdateStats stats;
  changed_cells_.clear();
  if (query_count_ == 0) return stats;
  const bool full = needs_full_pass_;
  stats.full_pass = full;
  for (int index : map.allocatedTiles()) {
    const MapTile& tile = *map.tileByIndex(index);
    if (!full && tile.version <= seen_generation_) continue;
    computeTile(tile, full, stats,
                [&](int local) { return tile.cell_version[local] > seen_generation_; });
  }
  seen_generation_ = map.generation();
  needs_full_pass_ = false;
  return stats;
}

SimilarityUpdateStats SimilarityEngine::update(std::span<const ReplicaTile> tiles,
                                               std::uint64_t generation) {
  SimilarityUpdateStats stats;
  changed_cells_.clear();
  if (query_count_ == 0) return stats;
  const bool full = needs_full_pass_;
  stats.full_pass = full;
  for (const ReplicaTile& r : tiles) {
    if (!full && r.version <= seen_generation_) continue;
    computeTile(*r.tile, full, stats, [](int) { return true; });
  }
  seen_generation_ = generation;
  needs_full_pass_ = false;
  return stats;
}

float similarityReference(const float* feature, const float* query, int dim) {
  double acc = 0.0;
  for (int k = 0; k < dim; ++k) acc += static_cast<double>(feature[k]) * query[k];
  return static_cast<float>(acc);
}

}  // namespace divnav
