#include "divnav/nav/cluster_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "layer_checks.hpp"

namespace divnav::nav {
namespace {

constexpr int kDx8[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy8[8] = {0, 0, 1, -1, 1, -1, 1, -1};
constexpr float kOutside = -1.0f;  ///< n outside D: below every normalised value.

}  // namespace

Status ClusterConfig::validate() const {
  if (!std::isfinite(window_m) || window_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "cluster window_m must be finite and >= 0"};
  }
  if (!std::isfinite(grow_ratio) || grow_ratio <= 0.0f || grow_ratio > 1.0f) {
    return {ErrorCode::kInvalidArgument, "cluster grow_ratio must be in (0, 1]"};
  }
  if (min_cluster_cells < 1) {
    return {ErrorCode::kInvalidArgument, "cluster min_cluster_cells must be >= 1"};
  }
  if (!std::isfinite(max_explored_distance_m) || max_explored_distance_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "cluster max_explored_distance_m must be finite, >= 0"};
  }
  if (!std::isfinite(score_offset)) {
    return {ErrorCode::kInvalidArgument, "cluster score_offset must be finite"};
  }
  return Status::ok();
}

std::string ClusterConfig::describe() const {
  std::ostringstream s;
  s << "cluster: window " << window_m << " m, grow ratio " << grow_ratio << ", min "
    << min_cluster_cells << " cells, max distance to E " << max_explored_distance_m
    << " m, score offset " << score_offset;
  return s.str();
}

ClusterExtractor::ClusterExtractor() = default;

Status ClusterExtractor::setConfig(const ClusterConfig& config) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  return Status::ok();
}

void ClusterExtractor::resize(std::size_t cells) {
  if (norm_.size() == cells) return;
  norm_.assign(cells, kOutside);
  row_max_.assign(cells, kOutside);
  win_max_.assign(cells, kOutside);
  maxima_.assign(cells, 0);
  region_.assign(cells, 0);
  queue_.assign(cells, 0);
}

Status ClusterExtractor::extract(const GridGeometry& grid, const ExplorationLayers& layers,
                                 std::span<const float> s_comb, std::vector<NavCandidate>& out) {
  out.clear();
  stats_ = {};
  if (Status s = detail::checkInputs(grid, layers, s_comb); !s) return s;
  const int nx = grid.size_x;
  const int ny = grid.size_y;
  const auto cells = static_cast<std::size_t>(grid.cellCount());
  resize(cells);
  std::fill(region_.begin(), region_.end(), 0);

  const std::uint8_t* explored = layers.explored.data();
  const std::uint8_t* checked = layers.checked.data();

  // 1. Min-max normalisation over D = E - C.
  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < cells; ++i) {
    if (explored[i] && !checked[i]) {
      lo = std::min(lo, s_comb[i]);
      hi = std::max(hi, s_comb[i]);
      ++stats_.domain_cells;
    }
  }
  if (stats_.domain_cells == 0 || !(hi - lo >= 1e-6f)) return Status::ok();
  const float inv_range = 1.0f / (hi - lo);
  for (std::size_t i = 0; i < cells; ++i) {
    norm_[i] = (explored[i] && !checked[i]) ? (s_comb[i] - lo) * inv_range : kOutside;
  }

  // 2. Window maximum (separable: rows, then columns), then the local maxima.
  const int h = static_cast<int>(std::lround(config_.window_m / grid.cell_size_m)) / 2;
  for (int iy = 0; iy < ny; ++iy) {
    const float* row = norm_.data() + static_cast<std::size_t>(iy) * nx;
    float* dst = row_max_.data() + static_cast<std::size_t>(iy) * nx;
    for (int ix = 0; ix < nx; ++ix) {
      float m = kOutside;
      const int x0 = std::max(0, ix - h), x1 = std::min(nx - 1, ix + h);
      for (int x = x0; x <= x1; ++x) m = std::max(m, row[x]);
      dst[ix] = m;
    }
  }
  for (int iy = 0; iy < ny; ++iy) {
    const int y0 = std::max(0, iy - h), y1 = std::min(ny - 1, iy + h);
    float* dst = win_max_.data() + static_cast<std::size_t>(iy) * nx;
    std::copy_n(row_max_.data() + static_cast<std::size_t>(y0) * nx, nx, dst);
    for (int y = y0 + 1; y <= y1; ++y) {
      const float* src = row_max_.data() + static_cast<std::size_t>(y) * nx;
      for (int ix = 0; ix < nx; ++ix) dst[ix] = std::max(dst[ix], src[ix]);
    }
  }
  std::size_t maxima_count = 0;
  for (std::size_t i = 0; i < cells; ++i) {
    if (norm_[i] > 0.0f && norm_[i] >= win_max_[i]) {
      maxima_[maxima_count++] = static_cast<std::int32_t>(i);
    }
  }
  stats_.local_maxima = static_cast<std::int64_t>(maxima_count);
  // Decreasing n; ties by index so the order is deterministic.
  std::sort(maxima_.begin(), maxima_.begin() + static_cast<std::ptrdiff_t>(maxima_count),
            [this](std::int32_t a, std::int32_t b) {
              return norm_[a] != norm_[b] ? norm_[a] > norm_[b] : a < b;
            });

  // 3-5. Region growing from each unassigned maximum.
  const double max_d_cells = config_.max_explored_distance_m / grid.cell_size_m;
  const int reach = static_cast<int>(std::floor(max_d_cells));
  std::int32_t region_id = 0;
  for (std::size_t m = 0; m < maxima_count; ++m) {
    const std::int32_t seed = maxima_[m];
    if (region_[seed] != 0) continue;
    const float threshold = config_.grow_ratio * norm_[seed];
    const std::int32_t id = ++region_id;
    region_[seed] = id;
    std::size_t head = 0, tail = 0;
    queue_[tail++] = seed;
    double sum_x = 0.0, sum_y = 0.0;
    float peak = -std::numeric_limits<float>::infinity();
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      const int ix = i % nx, iy = i / nx;
      sum_x += grid.centerX(ix);
      sum_y += grid.centerY(iy);
      peak = std::max(peak, s_comb[i]);
      for (int k = 0; k < 8; ++k) {
        const int jx = ix + kDx8[k], jy = iy + kDy8[k];
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::int32_t j = jy * nx + jx;
        if (region_[j] != 0 || norm_[j] < threshold || norm_[j] == kOutside) continue;
        region_[j] = id;
        queue_[tail++] = j;
      }
    }
    ++stats_.regions;
    if (static_cast<int>(tail) < config_.min_cluster_cells) continue;
    const double cx = sum_x / static_cast<double>(tail);
    const double cy = sum_y / static_cast<double>(tail);
    const auto centre = grid.cellAt(cx, cy);
    if (!centre) continue;
    const std::int32_t ci = grid.linear(*centre);
    if (checked[ci]) continue;
    bool near_explored = explored[ci] != 0;
    for (int dy = -reach; dy <= reach && !near_explored; ++dy) {
      for (int dx = -reach; dx <= reach && !near_explored; ++dx) {
        if (dx * dx + dy * dy > max_d_cells * max_d_cells) continue;
        const CellIndex q{centre->ix + dx, centre->iy + dy};
        near_explored = grid.contains(q) && explored[grid.linear(q)];
      }
    }
    if (!near_explored) continue;
    NavCandidate c;
    c.source = CandidateSource::kCluster;
    c.cell = *centre;
    c.x_m = cx;
    c.y_m = cy;
    c.score = peak + config_.score_offset;
    c.size_cells = static_cast<int>(tail);
    out.push_back(c);
    ++stats_.clusters;
  }
  return Status::ok();
}

}  // namespace divnav::nav
