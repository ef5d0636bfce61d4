#pragma once
/// @file relation_operators.hpp
/// Non-proximity relations as map operators on the blended map S_comb (beyond the paper, issue 17;
/// the paper's intersection can only express "near"). Every operator turns the similarity map of
/// the related object or room (S_X, dense, `size_x * size_y` floats, cell (ix, iy) at
/// `iy * size_x + ix`, docs/conventions.md) into a factor map m(c) in [1 - beta, 1], and
///
///   S'(c) + o = (S_comb(c) + o) * m(c)                                                (R0)
///
/// where o = `RelationOperatorConfig::score_offset` (default 1: S is a dot product in [-1, 1] and
/// the goal scores are S + 1 >= 0, shared/docs/method.md 5; with o = 0 it is the issue's
/// S' = S_comb * m). Several relations multiply their factors. Definitions (distances in metres
/// between cell centres, `cell_size_m` per cell; "X" = the cells c with S_X(c) >= threshold):
///
///   d_X(c)   = Euclidean distance from c to the nearest cell of X (0 in X; +inf if X is empty),
///              the exact distance transform of the thresholded map.
///   Negative containment / proximity ("not in R", "not near X", "away from X", "without X"),
///   radius r >= 0:
///     penalty(d) = 1 if d <= 0 (in X), 1 - d / r if 0 < d < r, 0 if d >= r (r = 0: inside only),
///     m = 1 - beta * penalty(d_X)  (an empty X: m = 1, nothing to stay away from).    (R1)
///   Far from X, saturation distance D > 0:
///     reward(d)  = min(d / D, 1) (0 in X, 1 everywhere when X is empty),
///     m = 1 - beta + beta * reward(d_X).                                              (R2)
///   Between X and Y, half-width w >= 0, soft edge f >= 0:
///     P = argmax S_X, Q = argmax S_Y (first cell in index order on ties),
///     d_PQ(c) = distance from c to the segment P-Q (to P when P == Q),
///     band(d) = 1 if d <= w, 1 - (d - w) / f if w < d < w + f (f > 0), 0 beyond,
///     m = 1 - beta + beta * band(d_PQ).                                               (R3)
///     If max S_X or max S_Y is below `min_peak` the peaks mean nothing yet: m = 1 (not applied).
///   Directional ("left of", "in front of", "behind"): no operator (isMappedRelation() is false):
///     they depend on the viewpoint and are checked at validation time only.
///
/// Allocation-free on success after RelationScratch::reserve() (an error Status carries a message);
/// every function checks its input first and changes nothing when it returns an error. Cost per
/// call: O(cells) (two 1-D passes of the distance transform, or one pass for "between").

#include <cstddef>
#include <cstdint>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/language/relation_kind.hpp"

namespace divnav {

/// The dense grid the maps live on (the map's GridGeometry, in floats).
struct RelationGrid {
  int size_x = 0;            ///< Cells along x, > 0.
  int size_y = 0;            ///< Cells along y, > 0.
  float cell_size_m = 0.1f;  ///< Edge of a square cell, metres, > 0.
  std::size_t cells() const noexcept {
    return static_cast<std::size_t>(size_x) * static_cast<std::size_t>(size_y);
  }
};

/// Defaults of the operators (filled from deploy/ by the query stage). Units in the names.
struct RelationOperatorConfig {
  float beta = 0.8f;  ///< Strength in [0, 1]: the factor never falls below 1 - beta.
  /// Threshold of a related map: X = {c : S_X(c) >= threshold}. Similarity units (dot product).
  float threshold = 0.5f;
  float negative_proximity_radius_m = 1.0f;    ///< r of "not near X" when none is stated.
  float negative_containment_radius_m = 0.0f;  ///< r of "not in R" when none is stated.
  float far_saturation_m = 3.0f;               ///< D of "far from X" when none is stated, > 0.
  float between_half_width_m = 0.5f;           ///< w of "between X and Y".
  float between_falloff_m = 0.5f;              ///< f of "between X and Y" (0: hard band).
  float between_min_peak = 0.0f;               ///< Peaks below it leave the map unchanged.
  float score_offset = 1.0f;                   ///< o in (R0).

  /// kInvalidArgument naming the bad field (non-finite, beta outside [0, 1], a negative radius,
  /// a saturation distance <= 0).
  Status validate() const;
};

/// Buffers the operators work in, kept by the caller (one per query stage). NOT thread safe.
class RelationScratch {
 public:
  /// Sizes every buffer for a grid (allocates; call at configure time or when the grid changes).
  /// kInvalidArgument for a non-positive size or more than 2^26 cells.
  Status reserve(int size_x, int size_y);
  int sizeX() const noexcept { return size_x_; }
  int sizeY() const noexcept { return size_y_; }
  /// The last factor map m computed by applyRelation() (size_x * size_y floats).
  const float* factor() const noexcept { return factor_.data(); }
  /// The last distance map d_X in metres (+inf where X is empty), or the segment distance d_PQ.
  const float* distance() const noexcept { return dist_.data(); }

 private:
  friend struct RelationScratchAccess;
  int size_x_ = 0;
  int size_y_ = 0;
  std::vector<std::uint8_t> mask_;
  std::vector<float> dist_;    ///< squared distances in cells, then metres
  std::vector<float> factor_;  ///< m
  std::vector<float> line_f_;  ///< one row or column of squared distances
  std::vector<float> line_z_;  ///< envelope boundaries (n + 1)
  std::vector<int> line_v_;    ///< envelope parabola positions (n)
};

/// What an operator did (evidence for "constraint not satisfied" reports).
struct RelationOperatorReport {
  bool applied = false;           ///< False if the operator left the map unchanged (m = 1).
  std::size_t related_cells = 0;  ///< |X| (penalty, far-from); 0 for between.
  std::int64_t peak_a = -1;       ///< Between: argmax of S_X (linear index); else -1.
  std::int64_t peak_b = -1;       ///< Between: argmax of S_Y.
  float min_factor = 1.0f;        ///< Smallest m over the grid.
};

/// Exact Euclidean distance transform (two passes of the lower envelope of parabolas,
/// Felzenszwalb and Huttenlocher 2012): out[c] = cell_size_m * min over mask cells m of
/// |c - m| (cells), 0 on mask cells, +inf everywhere if the mask is empty.
/// @param mask  size_x * size_y bytes, non-zero = in the set. @param out size_x * size_y floats.
/// kInvalidArgument for a bad grid or a scratch not reserved for it. NOT thread safe (scratch).
Status distanceTransform(const RelationGrid& grid, const std::uint8_t* mask, float* out,
                         RelationScratch& scratch);

/// Brute-force reference of distanceTransform (O(cells^2); tests only). Same output.
void distanceTransformReference(const RelationGrid& grid, const std::uint8_t* mask, float* out);

/// penalty(d) of (R1) for radius r. Thread safe.
float negativePenalty(float distance_m, float radius_m) noexcept;
/// reward(d) of (R2) for saturation D > 0. Thread safe.
float farReward(float distance_m, float saturation_m) noexcept;
/// band(d) of (R3). Thread safe.
float betweenBand(float distance_m, float half_width_m, float falloff_m) noexcept;
/// Distance in metres from cell (ix, iy) to the segment between cells p and q (cell units, then
/// scaled by cell_size_m). Thread safe.
float segmentDistance(int ix, int iy, int px, int py, int qx, int qy, float cell_size_m) noexcept;

/// The maps one relation needs: `related` = S_X (the object or room), `related_b` = S_Y for
/// "between" (else nullptr). Each grid.cells() finite floats.
struct RelationMaps {
  const float* related = nullptr;
  const float* related_b = nullptr;
};

/// Computes the factor map m of one relation into scratch.factor() (no change to S_comb):
/// kNegativeContainment / kNegativeProximity -> (R1), kFarFrom -> (R2), kBetween -> (R3).
/// `radius_m` < 0 takes the config's default radius of the kind (r, D or w).
/// Errors (nothing changed): kInvalidArgument for a bad grid or config, a scratch not reserved
/// for the grid, a missing map, or a kind without an operator (kProximity is the intersection,
/// kDirectional and kOther are validation only); kNonFinite for a NaN/inf in a related map.
/// NOT thread safe (scratch).
Status relationFactor(const RelationGrid& grid, RelationKind kind, const RelationMaps& maps,
                      float radius_m, const RelationOperatorConfig& config,
                      RelationScratch& scratch, RelationOperatorReport* report = nullptr);

/// (R0): out[c] + o = (s_comb[c] + o) * factor[c] for c in [0, n). `out` may be `s_comb`
/// (in place). No checks (the factor comes from relationFactor). Thread safe.
void applyRelationFactor(const float* s_comb, const float* factor, std::size_t n,
                         float score_offset, float* out) noexcept;

/// relationFactor() then applyRelationFactor() from `s_comb` into `out` (`out` may be `s_comb`:
/// in place, per tick on the dense S_comb). kNonFinite also for a NaN/inf in s_comb. On error
/// `out` is unchanged. NOT thread safe (scratch).
Status applyRelation(const RelationGrid& grid, RelationKind kind, const RelationMaps& maps,
                     float radius_m, const RelationOperatorConfig& config, RelationScratch& scratch,
                     const float* s_comb, float* out, RelationOperatorReport* report = nullptr);

/// A threshold between the lowest and the highest value of a map: lo + fraction * (hi - lo)
/// (a relative alternative to a fixed `threshold`). kInvalidArgument for an empty map or a
/// fraction outside [0, 1], kNonFinite for a NaN/inf value. Thread safe.
Expected<float> relativeThreshold(const float* map, std::size_t n, float fraction);

}  // namespace divnav
