#pragma once
/// @file similarity_engine.hpp
/// Similarity maps S_i(x, y) = dot(F(x, y), q_i) for a set of unit text embeddings, and their blend
/// S_comb (shared/docs/method.md sections 5 and 7). Incremental: only cells whose feature or
/// precision changed since the last update() are recomputed; a new query set triggers one full
/// pass. Unobserved cells (c = 0) score 0. F is not renormalised (OneMap).

#include <cstdint>
#include <span>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/query/blend.hpp"

namespace divnav {

/// A tile as a reader of the tile stream holds it (graph/tile_replica.hpp): the tile, owned
/// elsewhere (a shared message), and the version the reader gave it when it arrived. A tile newer
/// than the last update counts as changed in every cell (the reader does not trust the producer's
/// cell versions: they restart with the producer).
struct ReplicaTile {
  const MapTile* tile = nullptr;
  std::uint64_t version = 0;
};

struct SimilarityUpdateStats {
  std::int64_t tiles_visited = 0;
  std::int64_t cells_recomputed = 0;
  bool full_pass = false;
};

/// NOT thread safe. Dense output maps over the whole grid (linear cell index), sized once.
class SimilarityEngine {
 public:
  SimilarityEngine(const BeliefMapConfig& map_config, float alpha = kDefaultBlendAlpha);

  /// Sets the query set: `count` embeddings of featureDim() floats each, row-major (primary first).
  /// Each must be finite with norm within 1e-3 of 1 (renormalised) -- otherwise kInvalidArgument /
  /// kNonFinite and the previous query set stays. 1 <= count <= 64. Only the first `blended`
  /// maps (1..count; -1: all) go into S_comb and S_int; the others (the related texts of the
  /// non-proximity relations, issue 17) are computed alongside for the relation operators.
  Status setQueries(std::span<const float> embeddings, int count, int blended = -1);
  int queryCount() const noexcept { return query_count_; }
  /// The maps blended into S_comb (the first blendedCount() of queryCount()).
  int blendedCount() const noexcept { return blended_count_; }

  /// Brings S_i and S_comb up to date with `map` (same config as the constructor's): the cells
  /// whose cell_version is newer than the last update.
  SimilarityUpdateStats update(const BeliefMap& map);
  /// The same over a replica of the map held as shared tiles: every cell of a tile whose version
  /// is newer than the last update; `generation` is the replica's newest version. An engine reads
  /// one kind of source (the versions of the two are not comparable).
  SimilarityUpdateStats update(std::span<const ReplicaTile> tiles, std::uint64_t generation);

  const std::vector<float>& similarity(int query) const { return maps_[query]; }
  const std::vector<float>& combined() const noexcept { return combined_; }
  /// S_int = min_i S_i (S_comb with alpha = 1).
  const std::vector<float>& intersection() const noexcept { return intersection_; }
  /// Linear indices of the cells the last update() recomputed (empty after a full pass).
  const std::vector<int>& lastChangedCells() const noexcept { return changed_cells_; }
  float alpha() const noexcept { return alpha_; }

 private:
  void computeCell(const float* feature, float precision, int linear);
  /// Recomputes the cells of `tile` for which changed(local) holds.
  template <typename Changed>
  void computeTile(const MapTile& tile, bool full, SimilarityUpdateStats& stats, Changed&& changed);

  BeliefMapConfig config_;
  float alpha_;
  int query_count_ = 0;
  int blended_count_ = 0;
  std::vector<float> queries_;            ///< query_count_ x f.
  std::vector<std::vector<float>> maps_;  ///< S_i, dense.
  std::vector<float> combined_;           ///< S_comb, dense.
  std::vector<float> intersection_;       ///< S_int, dense.
  std::uint64_t seen_generation_ = 0;
  bool needs_full_pass_ = true;
  std::vector<float> scratch_;  ///< One feature (float16 storage).
  std::vector<int> changed_cells_;
};

/// Reference for tests: S_i of one cell with double accumulation.
float similarityReference(const float* feature, const float* query, int dim);

}  // namespace divnav
