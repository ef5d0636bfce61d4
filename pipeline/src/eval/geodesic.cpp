#include "divnav/eval/geodesic.hpp"

#include <cmath>
#include <limits>
#include <queue>

namespace divnav::eval {

GeodesicField::GeodesicField(const sim::Scene& scene, const sim::AgentConfig& agent, double cell_m)
    : scene_(&scene), cell_m_(cell_m) {
  double xa = 1e9, ya = 1e9, xb = -1e9, yb = -1e9;
  for (const auto& r : scene.rooms) {
    xa = std::min(xa, r.x_min_m);
    ya = std::min(ya, r.y_min_m);
    xb = std::max(xb, r.x_max_m);
    yb = std::max(yb, r.y_max_m);
  }
  if (scene.rooms.empty()) return;
  x0_ = xa;
  y0_ = ya;
  nx_ = static_cast<int>(std::ceil((xb - xa) / cell_m_)) + 1;
  ny_ = static_cast<int>(std::ceil((yb - ya) / cell_m_)) + 1;
  free_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
  sim::ObstacleMap obstacles(scene, agent);
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      const double x = x0_ + (ix + 0.5) * cell_m_, y = y0_ + (iy + 0.5) * cell_m_;
      free_[static_cast<std::size_t>(iy) * nx_ + ix] =
          obstacles.discFree(x, y, agent.radius_m) ? 1 : 0;
    }
  }
}

int GeodesicField::cellOf(double x_m, double y_m) const {
  const int ix = static_cast<int>(std::floor((x_m - x0_) / cell_m_));
  const int iy = static_cast<int>(std::floor((y_m - y0_) / cell_m_));
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return -1;
  return iy * nx_ + ix;
}

double GeodesicField::footprintDistance(const sim::Scene& scene, std::uint32_t instance_id,
                                        double x_m, double y_m) {
  const sim::Instance* inst = scene.findInstance(instance_id);
  if (inst == nullptr) return -1.0;
  const double dx = std::max({inst->bounds.min_m.x() - x_m, 0.0, x_m - inst->bounds.max_m.x()});
  const double dy = std::max({inst->bounds.min_m.y() - y_m, 0.0, y_m - inst->bounds.max_m.y()});
  return std::hypot(dx, dy);
}

double GeodesicField::shortestToInstance(double x_m, double y_m, std::uint32_t instance_id,
                                         double radius_m) const {
  if (scene_->findInstance(instance_id) == nullptr) return -1.0;
  int start = cellOf(x_m, y_m);
  if (start < 0) return -1.0;
  if (!free_[static_cast<std::size_t>(start)]) {
    // The agent stands where the grid cell centre is not free (discretisation): nearest free cell.
    int best = -1;
    double bd = 1e9;
    const int sx = start % nx_, sy = start / nx_;
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        const int ix = sx + dx, iy = sy + dy;
        if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) continue;
        if (!free_[static_cast<std::size_t>(iy) * nx_ + ix]) continue;
        const double d = std::hypot(dx, dy);
        if (d < bd) {
          bd = d;
          best = iy * nx_ + ix;
        }
      }
    }
    if (best < 0) return -1.0;
    start = best;
  }
  std::vector<double> dist(free_.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[static_cast<std::size_t>(start)] = 0.0;
  open.push({0.0, start});
  const double diag = std::sqrt(2.0) * cell_m_;
  while (!open.empty()) {
    auto [d, c] = open.top();
    open.pop();
    if (d > dist[static_cast<std::size_t>(c)]) continue;
    const int ix = c % nx_, iy = c / nx_;
    const double cx = x0_ + (ix + 0.5) * cell_m_, cy = y0_ + (iy + 0.5) * cell_m_;
    if (footprintDistance(*scene_, instance_id, cx, cy) <= radius_m) return d;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int jx = ix + dx, jy = iy + dy;
        if (jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) continue;
        const int n = jy * nx_ + jx;
        if (!free_[static_cast<std::size_t>(n)]) continue;
        if (dx != 0 && dy != 0 &&
            (!free_[static_cast<std::size_t>(iy) * nx_ + jx] ||
             !free_[static_cast<std::size_t>(jy) * nx_ + ix])) {
          continue;
        }
        const double nd = d + ((dx != 0 && dy != 0) ? diag : cell_m_);
        if (nd < dist[static_cast<std::size_t>(n)]) {
          dist[static_cast<std::size_t>(n)] = nd;
          open.push({nd, n});
        }
      }
    }
  }
  return -1.0;
}

}  // namespace divnav::eval
