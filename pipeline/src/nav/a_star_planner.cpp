#include "divnav/nav/a_star_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace divnav::nav {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kFar = 1e30;  ///< "No obstacle" in the squared distance transform.
constexpr int kDx8[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy8[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// Exact 1D squared Euclidean distance transform of samples f[0..n) (lower envelope of parabolas,
/// Felzenszwalb and Huttenlocher 2012). v: n ints, z: n + 1 doubles, d: n doubles.
void distanceTransform1d(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  // z[0] = -inf, so the envelope never loses its first parabola to the loop below.
  for (int q = 1; q < n; ++q) {
    auto intersection = [&](int p) {
      return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) /
             (2.0 * q - 2.0 * p);
    };
    double s = intersection(v[k]);
    while (s <= z[k]) {
      --k;
      s = intersection(v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

const char* planErrorName(PlanError error) noexcept {
  switch (error) {
    case PlanError::kNone:
      return "none";
    case PlanError::kNoMap:
      return "no_map";
    case PlanError::kStartOutOfBounds:
      return "start_out_of_bounds";
    case PlanError::kGoalOutOfBounds:
      return "goal_out_of_bounds";
    case PlanError::kStartOccupied:
      return "start_occupied";
    case PlanError::kGoalOccupied:
      return "goal_occupied";
    case PlanError::kNoPath:
      return "no_path";
    case PlanError::kTimeout:
      return "timeout";
  }
  return "unknown";
}

Status PlanResult::status() const {
  switch (error) {
    case PlanError::kNone:
      return Status::ok();
    case PlanError::kNoMap:
      return {ErrorCode::kUnavailable, "no map: call setMap() before plan()"};
    case PlanError::kStartOutOfBounds:
    case PlanError::kGoalOutOfBounds:
      return {ErrorCode::kOutOfRange,
              std::string(planErrorName(error)) + ": the point is outside the map or not finite"};
    case PlanError::kStartOccupied:
    case PlanError::kGoalOccupied:
      return {ErrorCode::kUnavailable,
              std::string(planErrorName(error)) + ": no navigable cell within the snap radius"};
    case PlanError::kNoPath:
      return {ErrorCode::kUnavailable, "no_path: start and goal are not connected through N"};
    case PlanError::kTimeout:
      return {ErrorCode::kTimeout, "timeout: expansion limit reached before the goal"};
  }
  return {ErrorCode::kInternal, "unknown plan error"};
}

void pathToWaypoints(const GridGeometry& grid, const Path& path, std::vector<Waypoint>& out) {
  out.clear();
  for (const CellIndex& c : path.cells) out.push_back({grid.centerX(c.ix), grid.centerY(c.iy)});
}

Status PlannerConfig::validate() const {
  if (!std::isfinite(obstacle_influence_m) || obstacle_influence_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "planner obstacle_influence_m must be finite and >= 0"};
  }
  if (!std::isfinite(obstacle_cost_weight) || obstacle_cost_weight < 0.0) {
    return {ErrorCode::kInvalidArgument, "planner obstacle_cost_weight must be finite and >= 0"};
  }
  if (!std::isfinite(snap_radius_m) || snap_radius_m < 0.0) {
    return {ErrorCode::kInvalidArgument, "planner snap_radius_m must be finite and >= 0"};
  }
  if (max_expansions < 0) {
    return {ErrorCode::kInvalidArgument, "planner max_expansions must be >= 0 (0: unlimited)"};
  }
  return Status::ok();
}

std::string PlannerConfig::describe() const {
  std::ostringstream s;
  s << "planner: obstacle influence " << obstacle_influence_m << " m, weight "
    << obstacle_cost_weight << ", snap " << snap_radius_m << " m, corner cutting "
    << (allow_corner_cutting ? "on" : "off") << ", max expansions " << max_expansions;
  return s.str();
}

AStarPlanner::AStarPlanner() = default;

Status AStarPlanner::setConfig(const PlannerConfig& config) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  return Status::ok();
}

Status AStarPlanner::setMap(const GridGeometry& grid, std::span<const std::uint8_t> navigable,
                            std::span<const std::uint8_t> occupied) {
  if (grid.size_x <= 0 || grid.size_y <= 0 || !(grid.cell_size_m > 0.0) ||
      !std::isfinite(grid.cell_size_m)) {
    return {ErrorCode::kInvalidArgument, "grid must have positive sizes and a positive cell size"};
  }
  const auto cells = static_cast<std::size_t>(grid.cellCount());
  if (navigable.size() != cells || occupied.size() != cells) {
    return {ErrorCode::kSizeMismatch, "navigable has " + std::to_string(navigable.size()) +
                                          " and occupied " + std::to_string(occupied.size()) +
                                          " cells, the grid " + std::to_string(cells)};
  }
  const int nx = grid.size_x, ny = grid.size_y;
  if (navigable_.size() != cells || grid_.size_x != nx || grid_.size_y != ny) {
    navigable_.assign(cells, 0);
    distance_m_.assign(cells, 0.0f);
    multiplier_.assign(cells, 1.0f);
    edt_sq_.assign(cells, 0.0);
    const std::size_t line = static_cast<std::size_t>(std::max(nx, ny));
    edt_f_.assign(line, 0.0);
    edt_d_.assign(line, 0.0);
    edt_v_.assign(line, 0);
    edt_z_.assign(line + 1, 0.0);
    g_.assign(cells, 0.0);
    f_.assign(cells, 0.0);
    parent_.assign(cells, -1);
    seen_.assign(cells, 0);
    closed_.assign(cells, 0);
    heap_.assign(cells, 0);
    heap_pos_.assign(cells, -1);
    search_ = 0;
  }
  grid_ = grid;
  std::copy(navigable.begin(), navigable.end(), navigable_.begin());

  // Exact squared EDT: columns, then rows.
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      edt_f_[iy] = occupied[static_cast<std::size_t>(iy) * nx + ix] ? 0.0 : kFar;
    }
    distanceTransform1d(edt_f_.data(), ny, edt_d_.data(), edt_v_.data(), edt_z_.data());
    for (int iy = 0; iy < ny; ++iy) edt_sq_[static_cast<std::size_t>(iy) * nx + ix] = edt_d_[iy];
  }
  for (int iy = 0; iy < ny; ++iy) {
    double* row = edt_sq_.data() + static_cast<std::size_t>(iy) * nx;
    std::copy_n(row, nx, edt_f_.data());
    distanceTransform1d(edt_f_.data(), nx, edt_d_.data(), edt_v_.data(), edt_z_.data());
    std::copy_n(edt_d_.data(), nx, row);
  }
  const double influence = config_.obstacle_influence_m;
  for (std::size_t i = 0; i < cells; ++i) {
    const double d_m = edt_sq_[i] >= kFar / 2 ? std::numeric_limits<double>::infinity()
                                              : std::sqrt(edt_sq_[i]) * grid.cell_size_m;
    distance_m_[i] = static_cast<float>(d_m);
    const double closeness = influence > 0.0 ? std::max(0.0, 1.0 - d_m / influence) : 0.0;
    multiplier_[i] = static_cast<float>(1.0 + config_.obstacle_cost_weight * closeness);
  }
  has_map_ = true;
  return Status::ok();
}

std::size_t AStarPlanner::bufferBytes() const noexcept {
  return navigable_.capacity() + distance_m_.capacity() * sizeof(float) +
         multiplier_.capacity() * sizeof(float) +
         (edt_f_.capacity() + edt_z_.capacity() + edt_d_.capacity() + edt_sq_.capacity()) *
             sizeof(double) +
         edt_v_.capacity() * sizeof(int) + (g_.capacity() + f_.capacity()) * sizeof(double) +
         (parent_.capacity() + heap_.capacity() + heap_pos_.capacity()) * sizeof(std::int32_t) +
         (seen_.capacity() + closed_.capacity()) * sizeof(std::uint32_t);
}

bool AStarPlanner::snap(CellIndex& c) const noexcept {
  if (navigable_[grid_.linear(c)]) return true;
  const double r_cells = config_.snap_radius_m / grid_.cell_size_m;
  const int r = static_cast<int>(std::floor(r_cells));
  int best_d2 = std::numeric_limits<int>::max();
  CellIndex best = c;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int d2 = dx * dx + dy * dy;
      if (d2 >= best_d2 || d2 > r_cells * r_cells) continue;
      const CellIndex q{c.ix + dx, c.iy + dy};
      if (!grid_.contains(q) || !navigable_[grid_.linear(q)]) continue;
      best_d2 = d2;
      best = q;
    }
  }
  if (best_d2 == std::numeric_limits<int>::max()) return false;
  c = best;
  return true;
}

void AStarPlanner::siftUp(std::size_t pos) noexcept {
  const std::int32_t cell = heap_[pos];
  while (pos > 0) {
    const std::size_t up = (pos - 1) / 2;
    if (f_[heap_[up]] <= f_[cell]) break;
    heap_[pos] = heap_[up];
    heap_pos_[heap_[pos]] = static_cast<std::int32_t>(pos);
    pos = up;
  }
  heap_[pos] = cell;
  heap_pos_[cell] = static_cast<std::int32_t>(pos);
}

void AStarPlanner::siftDown(std::size_t pos) noexcept {
  const std::int32_t cell = heap_[pos];
  while (true) {
    std::size_t child = 2 * pos + 1;
    if (child >= heap_size_) break;
    if (child + 1 < heap_size_ && f_[heap_[child + 1]] < f_[heap_[child]]) ++child;
    if (f_[cell] <= f_[heap_[child]]) break;
    heap_[pos] = heap_[child];
    heap_pos_[heap_[pos]] = static_cast<std::int32_t>(pos);
    pos = child;
  }
  heap_[pos] = cell;
  heap_pos_[cell] = static_cast<std::int32_t>(pos);
}

void AStarPlanner::heapPush(std::int32_t cell, double f) noexcept {
  f_[cell] = f;
  heap_[heap_size_] = cell;
  heap_pos_[cell] = static_cast<std::int32_t>(heap_size_);
  ++heap_size_;
  siftUp(heap_size_ - 1);
}

void AStarPlanner::heapDecrease(std::int32_t cell, double f) noexcept {
  f_[cell] = f;
  siftUp(static_cast<std::size_t>(heap_pos_[cell]));
}

std::int32_t AStarPlanner::heapPop() noexcept {
  const std::int32_t top = heap_[0];
  heap_pos_[top] = -1;
  --heap_size_;
  if (heap_size_ > 0) {
    heap_[0] = heap_[heap_size_];
    siftDown(0);
  }
  return top;
}

PlanResult AStarPlanner::planWorld(double start_x_m, double start_y_m, double goal_x_m,
                                   double goal_y_m, Path& out) noexcept {
  out.clear();
  PlanResult r;
  if (!has_map_) return r;
  const auto s = grid_.cellAt(start_x_m, start_y_m);
  if (!s) {
    r.error = PlanError::kStartOutOfBounds;
    return r;
  }
  const auto g = grid_.cellAt(goal_x_m, goal_y_m);
  if (!g) {
    r.error = PlanError::kGoalOutOfBounds;
    return r;
  }
  return plan(*s, *g, out);
}

PlanResult AStarPlanner::planWorldTowards(double start_x_m, double start_y_m, double goal_x_m,
                                          double goal_y_m, Path& out) noexcept {
  out.clear();
  PlanResult r;
  if (!has_map_) return r;
  const auto s = grid_.cellAt(start_x_m, start_y_m);
  if (!s) {
    r.error = PlanError::kStartOutOfBounds;
    return r;
  }
  const auto g = grid_.cellAt(goal_x_m, goal_y_m);
  if (!g) {
    r.error = PlanError::kGoalOutOfBounds;
    return r;
  }
  return planTowards(*s, *g, out);
}

bool AStarPlanner::search(std::int32_t s, std::int32_t t, CellIndex goal, bool use_heuristic,
                          PlanResult& r) noexcept {
  if (search_ == std::numeric_limits<std::uint32_t>::max()) {
    std::fill(seen_.begin(), seen_.end(), 0u);
    std::fill(closed_.begin(), closed_.end(), 0u);
    search_ = 0;
  }
  const std::uint32_t id = ++search_;
  const int nx = grid_.size_x, ny = grid_.size_y;
  const double cell = grid_.cell_size_m;
  auto heuristic = [&](int ix, int iy) {
    if (!use_heuristic) return 0.0;
    const int dx = std::abs(ix - goal.ix), dy = std::abs(iy - goal.iy);
    const int lo = std::min(dx, dy), hi = std::max(dx, dy);
    return ((hi - lo) + kSqrt2 * lo) * cell;
  };
  heap_size_ = 0;
  seen_[s] = id;
  g_[s] = 0.0;
  parent_[s] = -1;
  heapPush(s, heuristic(s % nx, s / nx));
  bool found = false;
  while (heap_size_ > 0) {
    const std::int32_t i = heapPop();
    closed_[i] = id;
    if (i == t) {
      found = true;
      break;
    }
    if (config_.max_expansions > 0 && r.expansions >= config_.max_expansions) break;
    ++r.expansions;
    const int ix = i % nx, iy = i / nx;
    for (int k = 0; k < 8; ++k) {
      const int jx = ix + kDx8[k], jy = iy + kDy8[k];
      if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
      const std::int32_t j = jy * nx + jx;
      if (!navigable_[j] || closed_[j] == id) continue;
      const bool diagonal = k >= 4;
      if (diagonal && !config_.allow_corner_cutting &&
          (!navigable_[iy * nx + jx] || !navigable_[jy * nx + ix])) {
        continue;
      }
      const double g = g_[i] + (diagonal ? kSqrt2 : 1.0) * cell * multiplier_[j];
      if (seen_[j] != id) {
        seen_[j] = id;
        g_[j] = g;
        parent_[j] = i;
        heapPush(j, g + heuristic(jx, jy));
      } else if (g < g_[j]) {
        g_[j] = g;
        parent_[j] = i;
        heapDecrease(j, g + heuristic(jx, jy));
      }
    }
  }
  // Leave heap_pos_ clean for the next search (cells still queued keep a position otherwise).
  for (std::size_t k = 0; k < heap_size_; ++k) heap_pos_[heap_[k]] = -1;
  heap_size_ = 0;
  return found;
}

void AStarPlanner::extractPath(std::int32_t t, PlanResult& r, Path& out) const {
  const double cell = grid_.cell_size_m;
  r.error = PlanError::kNone;
  r.cost = g_[t];
  for (std::int32_t i = t; i != -1; i = parent_[i]) out.cells.push_back(grid_.fromLinear(i));
  std::reverse(out.cells.begin(), out.cells.end());
  out.cost = r.cost;
  for (std::size_t k = 1; k < out.cells.size(); ++k) {
    const bool diagonal =
        out.cells[k].ix != out.cells[k - 1].ix && out.cells[k].iy != out.cells[k - 1].iy;
    out.length_m += (diagonal ? kSqrt2 : 1.0) * cell;
  }
}

PlanResult AStarPlanner::plan(CellIndex start, CellIndex goal, Path& out) noexcept {
  out.clear();
  PlanResult r;
  if (!has_map_) return r;
  if (!grid_.contains(start)) {
    r.error = PlanError::kStartOutOfBounds;
    return r;
  }
  if (!grid_.contains(goal)) {
    r.error = PlanError::kGoalOutOfBounds;
    return r;
  }
  if (!snap(start)) {
    r.error = PlanError::kStartOccupied;
    return r;
  }
  if (!snap(goal)) {
    r.error = PlanError::kGoalOccupied;
    return r;
  }
  r.start = start;
  r.goal = goal;
  const std::int32_t t = grid_.linear(goal);
  if (!search(grid_.linear(start), t, goal, true, r)) {
    r.error = (config_.max_expansions > 0 && r.expansions >= config_.max_expansions)
                  ? PlanError::kTimeout
                  : PlanError::kNoPath;
    return r;
  }
  extractPath(t, r, out);
  return r;
}

PlanResult AStarPlanner::planTowards(CellIndex start, CellIndex goal, Path& out) noexcept {
  PlanResult r = plan(start, goal, out);
  if (r.error != PlanError::kGoalOccupied && r.error != PlanError::kNoPath) return r;
  // Unreachable goal: Dijkstra over the start's whole component, then the closed cell nearest
  // to the goal (ties: the cheaper one, then the lower index, so the answer is unique).
  out.clear();
  PlanResult p;
  p.start = start;
  if (!snap(p.start)) {  // cannot happen after kGoalOccupied / kNoPath; kept for safety
    p.error = PlanError::kStartOccupied;
    return p;
  }
  search(grid_.linear(p.start), -1, goal, false, p);
  if (config_.max_expansions > 0 && p.expansions >= config_.max_expansions) {
    p.error = PlanError::kTimeout;
    return p;
  }
  const std::uint32_t id = search_;  // the stamp of the search just run
  const int nx = grid_.size_x;
  std::int32_t best = -1;
  std::int64_t best_d2 = std::numeric_limits<std::int64_t>::max();
  const auto n = static_cast<std::int32_t>(closed_.size());
  for (std::int32_t i = 0; i < n; ++i) {
    if (closed_[i] != id) continue;
    const std::int64_t dx = i % nx - goal.ix, dy = i / nx - goal.iy;
    const std::int64_t d2 = dx * dx + dy * dy;
    if (d2 < best_d2 || (d2 == best_d2 && g_[i] < g_[best])) {
      best_d2 = d2;
      best = i;
    }
  }
  // best >= 0: the start itself is closed.
  p.goal = grid_.fromLinear(best);
  p.partial = true;
  extractPath(best, p, out);
  return p;
}

}  // namespace divnav::nav
