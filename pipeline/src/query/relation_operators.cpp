#include "divnav/query/relation_operators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace divnav {

/// The operators' access to the scratch buffers.
struct RelationScratchAccess {
  static std::uint8_t* mask(RelationScratch& s) noexcept { return s.mask_.data(); }
  static float* dist(RelationScratch& s) noexcept { return s.dist_.data(); }
  static float* factor(RelationScratch& s) noexcept { return s.factor_.data(); }
  static float* lineF(RelationScratch& s) noexcept { return s.line_f_.data(); }
  static float* lineZ(RelationScratch& s) noexcept { return s.line_z_.data(); }
  static int* lineV(RelationScratch& s) noexcept { return s.line_v_.data(); }
};

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::size_t kMaxCells = std::size_t{1} << 26;

Status invalid(const std::string& what) {
  return Status(ErrorCode::kInvalidArgument, "relation operator: " + what);
}

Status checkGrid(const RelationGrid& g) {
  if (g.size_x <= 0 || g.size_y <= 0) return invalid("grid size must be positive");
  if (g.cells() > kMaxCells) return invalid("grid has more than 2^26 cells");
  if (!std::isfinite(g.cell_size_m) || g.cell_size_m <= 0.0f) {
    return invalid("cell_size_m must be finite and > 0");
  }
  return Status::ok();
}

Status checkScratch(const RelationGrid& g, const RelationScratch& s) {
  if (s.sizeX() != g.size_x || s.sizeY() != g.size_y) {
    return invalid("scratch reserved for " + std::to_string(s.sizeX()) + "x" +
                   std::to_string(s.sizeY()) + ", grid is " + std::to_string(g.size_x) + "x" +
                   std::to_string(g.size_y) + " (call RelationScratch::reserve)");
  }
  return Status::ok();
}

Status checkFinite(const float* map, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(map[i])) {
      return Status(ErrorCode::kNonFinite, std::string("relation operator: ") + what +
                                               " has a non-finite value at cell " +
                                               std::to_string(i));
    }
  }
  return Status::ok();
}

/// 1-D squared distance transform of f[0..n) (kInf = not in the set) into d, over the lower
/// envelope of the parabolas (q - p)^2 + f[p] of the finite points only. All-kInf -> all kInf.
void edt1d(const float* f, int n, float* d, int* v, float* z) noexcept {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    const float fq = f[q] + static_cast<float>(q) * static_cast<float>(q);
    float s = -kInf;
    while (k >= 0) {
      const int p = v[k];
      const float fp = f[p] + static_cast<float>(p) * static_cast<float>(p);
      s = (fq - fp) / (2.0f * static_cast<float>(q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kInf : s;
    z[k + 1] = kInf;
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < static_cast<float>(q)) ++j;
    const float dq = static_cast<float>(q - v[j]);
    d[q] = dq * dq + f[v[j]];
  }
}

/// Squared distances in cells into `sq` (mask from scratch); returns the number of mask cells.
std::size_t squaredDistances(const RelationGrid& g, const std::uint8_t* mask, float* sq,
                             RelationScratch& s) noexcept {
  float* f = RelationScratchAccess::lineF(s);
  float* z = RelationScratchAccess::lineZ(s);
  int* v = RelationScratchAccess::lineV(s);
  std::size_t count = 0;
  // Pass 1 along x, row by row (contiguous).
  for (int iy = 0; iy < g.size_y; ++iy) {
    const std::size_t row = static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.size_x);
    for (int ix = 0; ix < g.size_x; ++ix) {
      const bool in = mask[row + static_cast<std::size_t>(ix)] != 0;
      count += in ? 1 : 0;
      f[ix] = in ? 0.0f : kInf;
    }
    edt1d(f, g.size_x, sq + row, v, z);
  }
  // Pass 2 along y, column by column; the column's result goes back through `f`'s twin buffer:
  // the first size_y floats of `f` hold the input, the output is written into the map directly.
  float* col_out = f + std::max(g.size_x, g.size_y);
  for (int ix = 0; ix < g.size_x; ++ix) {
    for (int iy = 0; iy < g.size_y; ++iy) {
      f[iy] = sq[static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.size_x) +
                 static_cast<std::size_t>(ix)];
    }
    edt1d(f, g.size_y, col_out, v, z);
    for (int iy = 0; iy < g.size_y; ++iy) {
      sq[static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.size_x) +
         static_cast<std::size_t>(ix)] = col_out[iy];
    }
  }
  return count;
}

void toMetres(float* sq, std::size_t n, float cell_size_m) noexcept {
  for (std::size_t i = 0; i < n; ++i) sq[i] = sq[i] == kInf ? kInf : std::sqrt(sq[i]) * cell_size_m;
}

std::size_t argmax(const float* map, std::size_t n) noexcept {
  std::size_t best = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (map[i] > map[best]) best = i;
  }
  return best;
}

float minOf(const float* v, std::size_t n) noexcept {
  float lo = 1.0f;
  for (std::size_t i = 0; i < n; ++i) lo = v[i] < lo ? v[i] : lo;
  return lo;
}

float defaultRadius(RelationKind kind, const RelationOperatorConfig& c) noexcept {
  switch (kind) {
    case RelationKind::kNegativeContainment:
      return c.negative_containment_radius_m;
    case RelationKind::kNegativeProximity:
      return c.negative_proximity_radius_m;
    case RelationKind::kFarFrom:
      return c.far_saturation_m;
    case RelationKind::kBetween:
      return c.between_half_width_m;
    default:
      return 0.0f;
  }
}

}  // namespace

Status RelationOperatorConfig::validate() const {
  const auto finite = [](float v) { return std::isfinite(v); };
  if (!finite(beta) || beta < 0.0f || beta > 1.0f) return invalid("beta must be in [0, 1]");
  if (!finite(threshold)) return invalid("threshold must be finite");
  if (!finite(negative_proximity_radius_m) || negative_proximity_radius_m < 0.0f) {
    return invalid("negative_proximity_radius_m must be finite and >= 0");
  }
  if (!finite(negative_containment_radius_m) || negative_containment_radius_m < 0.0f) {
    return invalid("negative_containment_radius_m must be finite and >= 0");
  }
  if (!finite(far_saturation_m) || far_saturation_m <= 0.0f) {
    return invalid("far_saturation_m must be finite and > 0");
  }
  if (!finite(between_half_width_m) || between_half_width_m < 0.0f) {
    return invalid("between_half_width_m must be finite and >= 0");
  }
  if (!finite(between_falloff_m) || between_falloff_m < 0.0f) {
    return invalid("between_falloff_m must be finite and >= 0");
  }
  if (!finite(between_min_peak)) return invalid("between_min_peak must be finite");
  if (!finite(score_offset)) return invalid("score_offset must be finite");
  return Status::ok();
}

Status RelationScratch::reserve(int size_x, int size_y) {
  if (Status s = checkGrid(RelationGrid{size_x, size_y, 1.0f}); !s.isOk()) return s;
  const std::size_t n = static_cast<std::size_t>(size_x) * static_cast<std::size_t>(size_y);
  const std::size_t line = static_cast<std::size_t>(std::max(size_x, size_y));
  mask_.assign(n, 0);
  dist_.assign(n, 0.0f);
  factor_.assign(n, 1.0f);
  line_f_.assign(2 * line, 0.0f);
  line_z_.assign(line + 1, 0.0f);
  line_v_.assign(line, 0);
  size_x_ = size_x;
  size_y_ = size_y;
  return Status::ok();
}

Status distanceTransform(const RelationGrid& grid, const std::uint8_t* mask, float* out,
                         RelationScratch& scratch) {
  if (Status s = checkGrid(grid); !s.isOk()) return s;
  if (Status s = checkScratch(grid, scratch); !s.isOk()) return s;
  if (mask == nullptr || out == nullptr) return invalid("mask and out must not be null");
  squaredDistances(grid, mask, out, scratch);
  toMetres(out, grid.cells(), grid.cell_size_m);
  return Status::ok();
}

void distanceTransformReference(const RelationGrid& grid, const std::uint8_t* mask, float* out) {
  const int sx = grid.size_x;
  const int sy = grid.size_y;
  for (int iy = 0; iy < sy; ++iy) {
    for (int ix = 0; ix < sx; ++ix) {
      long best = -1;
      for (int my = 0; my < sy; ++my) {
        for (int mx = 0; mx < sx; ++mx) {
          if (mask[static_cast<std::size_t>(my) * sx + mx] == 0) continue;
          const long dx = ix - mx;
          const long dy = iy - my;
          const long d2 = dx * dx + dy * dy;
          if (best < 0 || d2 < best) best = d2;
        }
      }
      out[static_cast<std::size_t>(iy) * sx + ix] =
          best < 0 ? kInf : std::sqrt(static_cast<float>(best)) * grid.cell_size_m;
    }
  }
}

float negativePenalty(float distance_m, float radius_m) noexcept {
  if (distance_m <= 0.0f) return 1.0f;
  if (distance_m >= radius_m) return 0.0f;
  return 1.0f - distance_m / radius_m;
}

float farReward(float distance_m, float saturation_m) noexcept {
  if (distance_m >= saturation_m) return 1.0f;  // also +inf: nothing to be far from
  if (distance_m <= 0.0f) return 0.0f;
  return distance_m / saturation_m;
}

float betweenBand(float distance_m, float half_width_m, float falloff_m) noexcept {
  if (distance_m <= half_width_m) return 1.0f;
  if (falloff_m <= 0.0f || distance_m >= half_width_m + falloff_m) return 0.0f;
  return 1.0f - (distance_m - half_width_m) / falloff_m;
}

float segmentDistance(int ix, int iy, int px, int py, int qx, int qy, float cell_size_m) noexcept {
  const float ux = static_cast<float>(qx - px);
  const float uy = static_cast<float>(qy - py);
  const float cx = static_cast<float>(ix - px);
  const float cy = static_cast<float>(iy - py);
  const float len2 = ux * ux + uy * uy;
  float t = 0.0f;
  if (len2 > 0.0f) t = std::clamp((cx * ux + cy * uy) / len2, 0.0f, 1.0f);
  const float dx = cx - t * ux;
  const float dy = cy - t * uy;
  return std::sqrt(dx * dx + dy * dy) * cell_size_m;
}

Status relationFactor(const RelationGrid& grid, RelationKind kind, const RelationMaps& maps,
                      float radius_m, const RelationOperatorConfig& config,
                      RelationScratch& scratch, RelationOperatorReport* report) {
  if (Status s = checkGrid(grid); !s.isOk()) return s;
  if (Status s = config.validate(); !s.isOk()) return s;
  if (Status s = checkScratch(grid, scratch); !s.isOk()) return s;
  if (!isMappedRelation(kind) || kind == RelationKind::kProximity) {
    return invalid(
        std::string("relation kind '") + std::string(relationKindName(kind)) +
        "' has no map operator (" +
        (kind == RelationKind::kProximity ? "it is the intersection of Q" : "validation only") +
        ")");
  }
  if (!std::isfinite(radius_m)) return invalid("radius_m must be finite (< 0: the default)");
  const float r = radius_m < 0.0f ? defaultRadius(kind, config) : radius_m;
  if (kind == RelationKind::kFarFrom && r <= 0.0f) {
    return invalid("the saturation distance of 'far from' must be > 0");
  }
  const std::size_t n = grid.cells();
  if (maps.related == nullptr) return invalid("the related map is missing");
  if (Status s = checkFinite(maps.related, n, "the related map"); !s.isOk()) return s;
  if (kind == RelationKind::kBetween) {
    if (maps.related_b == nullptr) return invalid("'between' needs a second related map");
    if (Status s = checkFinite(maps.related_b, n, "the second related map"); !s.isOk()) return s;
  }

  float* m = RelationScratchAccess::factor(scratch);
  float* dist = RelationScratchAccess::dist(scratch);
  const float beta = config.beta;
  RelationOperatorReport rep;
  if (kind == RelationKind::kBetween) {
    const std::size_t a = argmax(maps.related, n);
    const std::size_t b = argmax(maps.related_b, n);
    rep.peak_a = static_cast<std::int64_t>(a);
    rep.peak_b = static_cast<std::int64_t>(b);
    if (maps.related[a] < config.between_min_peak || maps.related_b[b] < config.between_min_peak) {
      std::fill(m, m + n, 1.0f);
      std::fill(dist, dist + n, kInf);
    } else {
      rep.applied = true;
      const int sx = grid.size_x;
      const int px = static_cast<int>(a % static_cast<std::size_t>(sx));
      const int py = static_cast<int>(a / static_cast<std::size_t>(sx));
      const int qx = static_cast<int>(b % static_cast<std::size_t>(sx));
      const int qy = static_cast<int>(b / static_cast<std::size_t>(sx));
      for (int iy = 0; iy < grid.size_y; ++iy) {
        for (int ix = 0; ix < sx; ++ix) {
          const std::size_t c = static_cast<std::size_t>(iy) * static_cast<std::size_t>(sx) +
                                static_cast<std::size_t>(ix);
          dist[c] = segmentDistance(ix, iy, px, py, qx, qy, grid.cell_size_m);
          m[c] = 1.0f - beta + beta * betweenBand(dist[c], r, config.between_falloff_m);
        }
      }
    }
  } else {
    std::uint8_t* mask = RelationScratchAccess::mask(scratch);
    for (std::size_t c = 0; c < n; ++c) mask[c] = maps.related[c] >= config.threshold ? 1 : 0;
    rep.related_cells = squaredDistances(grid, mask, dist, scratch);
    toMetres(dist, n, grid.cell_size_m);
    rep.applied = rep.related_cells > 0;
    if (kind == RelationKind::kFarFrom) {
      for (std::size_t c = 0; c < n; ++c) m[c] = 1.0f - beta + beta * farReward(dist[c], r);
    } else {
      for (std::size_t c = 0; c < n; ++c) m[c] = 1.0f - beta * negativePenalty(dist[c], r);
    }
  }
  rep.min_factor = minOf(m, n);
  if (report != nullptr) *report = rep;
  return Status::ok();
}

void applyRelationFactor(const float* s_comb, const float* factor, std::size_t n,
                         float score_offset, float* out) noexcept {
  for (std::size_t c = 0; c < n; ++c)
    out[c] = (s_comb[c] + score_offset) * factor[c] - score_offset;
}

Status applyRelation(const RelationGrid& grid, RelationKind kind, const RelationMaps& maps,
                     float radius_m, const RelationOperatorConfig& config, RelationScratch& scratch,
                     const float* s_comb, float* out, RelationOperatorReport* report) {
  if (Status s = checkGrid(grid); !s.isOk()) return s;
  if (s_comb == nullptr || out == nullptr) return invalid("s_comb and out must not be null");
  // The scratch gives the size the caller's buffers are for: checked before they are read.
  if (Status s = checkScratch(grid, scratch); !s.isOk()) return s;
  if (Status s = checkFinite(s_comb, grid.cells(), "S_comb"); !s.isOk()) return s;
  if (Status s = relationFactor(grid, kind, maps, radius_m, config, scratch, report); !s.isOk()) {
    return s;
  }
  applyRelationFactor(s_comb, RelationScratchAccess::factor(scratch), grid.cells(),
                      config.score_offset, out);
  return Status::ok();
}

Expected<float> relativeThreshold(const float* map, std::size_t n, float fraction) {
  if (map == nullptr || n == 0) return invalid("relativeThreshold needs a non-empty map");
  if (!std::isfinite(fraction) || fraction < 0.0f || fraction > 1.0f) {
    return invalid("fraction must be in [0, 1]");
  }
  if (Status s = checkFinite(map, n, "the map"); !s.isOk()) return s;
  const auto [lo, hi] = std::minmax_element(map, map + n);
  return *lo + fraction * (*hi - *lo);
}

}  // namespace divnav
