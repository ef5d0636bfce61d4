#include "divnav/nav/frontier_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "layer_checks.hpp"

namespace divnav::nav {
namespace {

constexpr int kDx8[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy8[8] = {0, 0, 1, -1, 1, -1, 1, -1};

}  // namespace

Status FrontierConfig::validate() const {
  if (!std::isfinite(bfs_radius_m) || bfs_radius_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "frontier bfs_radius_m must be finite and >= 0"};
  }
  if (!std::isfinite(min_pocket_area_m2) || min_pocket_area_m2 < 0.0) {
    return {ErrorCode::kInvalidArgument, "frontier min_pocket_area_m2 must be finite and >= 0"};
  }
  if (min_segment_cells < 1) {
    return {ErrorCode::kInvalidArgument, "frontier min_segment_cells must be >= 1"};
  }
  if (!std::isfinite(score_offset)) {
    return {ErrorCode::kInvalidArgument, "frontier score_offset must be finite"};
  }
  return Status::ok();
}

std::string FrontierConfig::describe() const {
  std::ostringstream s;
  s << "frontier: bfs_radius " << bfs_radius_m << " m, min pocket " << min_pocket_area_m2
    << " m^2, min segment " << min_segment_cells << " cells, score offset " << score_offset;
  return s.str();
}

FrontierExtractor::FrontierExtractor() = default;

Status FrontierExtractor::setConfig(const FrontierConfig& config) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  return Status::ok();
}

void FrontierExtractor::resize(std::size_t cells) {
  if (explored_.size() == cells) return;
  explored_.assign(cells, 0);
  frontier_.assign(cells, 0);
  label_.assign(cells, 0);
  queue_.assign(cells, 0);
  segment_.assign(cells, 0);
  parent_.assign(cells, -1);
  depth_.assign(cells, 0);
  stamp_.assign(cells, 0);
  stamp_value_ = 0;
}

std::uint32_t FrontierExtractor::nextStamp() {
  if (stamp_value_ == std::numeric_limits<std::uint32_t>::max()) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    stamp_value_ = 0;
  }
  return ++stamp_value_;
}

Status FrontierExtractor::extract(const GridGeometry& grid, const ExplorationLayers& layers,
                                  std::span<const float> s_comb, std::vector<NavCandidate>& out) {
  out.clear();
  stats_ = {};
  if (Status s = detail::checkInputs(grid, layers, s_comb); !s) return s;
  const int nx = grid.size_x;
  const int ny = grid.size_y;
  const auto cells = static_cast<std::size_t>(grid.cellCount());
  resize(cells);

  const std::uint8_t* observed = layers.observed.data();
  const std::uint8_t* navigable = layers.navigable.data();
  std::copy(layers.explored.begin(), layers.explored.end(), explored_.begin());
  std::fill(frontier_.begin(), frontier_.end(), 0);

  // 1. Fill small enclosed pockets of non-E cells (4-connected components not touching the border).
  const double cell_area_m2 = grid.cell_size_m * grid.cell_size_m;
  std::fill(label_.begin(), label_.end(), 0);
  for (std::int32_t seed = 0; seed < static_cast<std::int32_t>(cells); ++seed) {
    if (explored_[seed] || label_[seed]) continue;
    label_[seed] = 1;
    std::size_t head = 0, tail = 0;
    queue_[tail++] = seed;
    bool touches_border = false;
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      const int ix = i % nx, iy = i / nx;
      if (ix == 0 || iy == 0 || ix == nx - 1 || iy == ny - 1) touches_border = true;
      for (int k = 0; k < 4; ++k) {
        const int jx = ix + kDx8[k], jy = iy + kDy8[k];
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::int32_t j = jy * nx + jx;
        if (explored_[j] || label_[j]) continue;
        label_[j] = 1;
        queue_[tail++] = j;
      }
    }
    if (!touches_border && static_cast<double>(tail) * cell_area_m2 < config_.min_pocket_area_m2) {
      for (std::size_t q = 0; q < tail; ++q) explored_[queue_[q]] = 1;
      ++stats_.pockets_filled;
      stats_.pocket_cells_filled += static_cast<std::int64_t>(tail);
    }
  }

  // 2. Largest 8-connected region of E'.
  std::fill(label_.begin(), label_.end(), 0);
  std::int32_t next_label = 0, best_label = 0;
  std::size_t best_size = 0;
  for (std::int32_t seed = 0; seed < static_cast<std::int32_t>(cells); ++seed) {
    if (!explored_[seed] || label_[seed]) continue;
    const std::int32_t id = ++next_label;
    label_[seed] = id;
    std::size_t head = 0, tail = 0;
    queue_[tail++] = seed;
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      const int ix = i % nx, iy = i / nx;
      for (int k = 0; k < 8; ++k) {
        const int jx = ix + kDx8[k], jy = iy + kDy8[k];
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::int32_t j = jy * nx + jx;
        if (!explored_[j] || label_[j]) continue;
        label_[j] = id;
        queue_[tail++] = j;
      }
    }
    if (tail > best_size) {
      best_size = tail;
      best_label = id;
    }
  }
  stats_.largest_region_cells = static_cast<std::int64_t>(best_size);
  if (best_label == 0) return Status::ok();

  // 3. Frontier cells: in R, a 4-neighbour in O - E', the 3x3 neighbourhood navigable.
  auto navigableAt = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < nx && y < ny && navigable[y * nx + x] != 0;
  };
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const std::int32_t i = iy * nx + ix;
      if (label_[i] != best_label) continue;
      bool borders_unexplored = false;
      for (int k = 0; k < 4 && !borders_unexplored; ++k) {
        const int jx = ix + kDx8[k], jy = iy + kDy8[k];
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::int32_t j = jy * nx + jx;
        borders_unexplored = observed[j] && !explored_[j];
      }
      if (!borders_unexplored) continue;
      bool all_navigable = true;
      for (int dy = -1; dy <= 1 && all_navigable; ++dy) {
        for (int dx = -1; dx <= 1 && all_navigable; ++dx) {
          all_navigable = navigableAt(ix + dx, iy + dy);
        }
      }
      if (!all_navigable) continue;
      frontier_[i] = 1;
      ++stats_.frontier_cells;
    }
  }

  // 4-6. Segments, midpoints, scores. label_ is reused: -1 marks frontier cells already segmented.
  const int bfs_steps = static_cast<int>(std::lround(config_.bfs_radius_m / grid.cell_size_m));
  for (std::int32_t seed = 0; seed < static_cast<std::int32_t>(cells); ++seed) {
    if (!frontier_[seed] || label_[seed] == -1) continue;
    // Collect the segment (8-connected frontier cells).
    std::size_t count = 0;
    label_[seed] = -1;
    segment_[count++] = seed;
    for (std::size_t head = 0; head < count; ++head) {
      const std::int32_t i = segment_[head];
      const int ix = i % nx, iy = i / nx;
      for (int k = 0; k < 8; ++k) {
        const int jx = ix + kDx8[k], jy = iy + kDy8[k];
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::int32_t j = jy * nx + jx;
        if (!frontier_[j] || label_[j] == -1) continue;
        label_[j] = -1;
        segment_[count++] = j;
      }
    }
    if (static_cast<int>(count) < config_.min_segment_cells) continue;

    // Double BFS inside the segment: the last cell reached from any cell is one end of a longest
    // geodesic; a BFS from that end finds the other end and the path between them.
    auto bfsInSegment = [&](std::int32_t from) {
      const std::uint32_t stamp = nextStamp();
      std::size_t head = 0, tail = 0;
      queue_[tail++] = from;
      stamp_[from] = stamp;
      parent_[from] = -1;
      std::int32_t last = from;
      while (head < tail) {
        const std::int32_t i = queue_[head++];
        last = i;
        const int ix = i % nx, iy = i / nx;
        for (int k = 0; k < 8; ++k) {
          const int jx = ix + kDx8[k], jy = iy + kDy8[k];
          if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
          const std::int32_t j = jy * nx + jx;
          if (!frontier_[j] || stamp_[j] == stamp) continue;
          stamp_[j] = stamp;
          parent_[j] = i;
          queue_[tail++] = j;
        }
      }
      return last;
    };
    const std::int32_t end_a = bfsInSegment(seed);
    const std::int32_t end_b = bfsInSegment(end_a);
    // Arc length of the path end_b -> end_a (following parents).
    auto stepLength = [nx](std::int32_t a, std::int32_t b) {
      const bool diagonal = (a % nx != b % nx) && (a / nx != b / nx);
      return diagonal ? std::sqrt(2.0) : 1.0;
    };
    double total = 0.0;
    for (std::int32_t i = end_b; parent_[i] != -1; i = parent_[i])
      total += stepLength(i, parent_[i]);
    // The path cell whose arc length from end_b is nearest to half the total (first on ties).
    std::int32_t goal = end_b;
    double walked = 0.0, best_gap = total / 2.0;
    for (std::int32_t i = end_b; parent_[i] != -1;) {
      walked += stepLength(i, parent_[i]);
      i = parent_[i];
      const double gap = std::abs(walked - total / 2.0);
      if (gap < best_gap - 1e-12) {
        best_gap = gap;
        goal = i;
      }
    }

    // Score: BFS from the goal through navigable cells, bfs_steps 8-connected steps.
    const std::uint32_t stamp = nextStamp();
    float best = -std::numeric_limits<float>::infinity();
    std::size_t head = 0, tail = 0;
    queue_[tail++] = goal;
    stamp_[goal] = stamp;
    depth_[goal] = 0;
    while (head < tail) {
      const std::int32_t i = queue_[head++];
      if (observed[i] && !explored_[i]) best = std::max(best, s_comb[i]);
      if (!navigable[i] || depth_[i] >= bfs_steps) continue;
      const int ix = i % nx, iy = i / nx;
      for (int k = 0; k < 8; ++k) {
        const int jx = ix + kDx8[k], jy = iy + kDy8[k];
        if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
        const std::int32_t j = jy * nx + jx;
        if (stamp_[j] == stamp) continue;
        stamp_[j] = stamp;
        depth_[j] = depth_[i] + 1;
        queue_[tail++] = j;
      }
    }
    if (!std::isfinite(best)) continue;  // Only possible with bfs_radius_m < one cell.

    const CellIndex gc = grid.fromLinear(goal);
    NavCandidate c;
    c.source = CandidateSource::kFrontier;
    c.cell = gc;
    c.x_m = grid.centerX(gc.ix);
    c.y_m = grid.centerY(gc.iy);
    c.score = best + config_.score_offset;
    c.size_cells = static_cast<int>(count);
    out.push_back(c);
    ++stats_.segments;
  }
  return Status::ok();
}

}  // namespace divnav::nav
