#include "reference_integrator.hpp"

#include <cmath>
#include <map>
#include <vector>

#include "divnav/integrators/pixel_weights.hpp"
#include "divnav/integrators/projection.hpp"

namespace divnav::testing {

namespace {
struct Acc {
  std::vector<double> feature;
  double weight = 0.0;
  int count = 0;
  bool obstacle = false;
};
}  // namespace

CellMeasurements integrateReference(const FrameInput& frame, const GridGeometry& grid,
                                    int feature_dim, const IntegrationConfig& config) {
  const int w = frame.depth.width_px;
  const int h = frame.depth.height_px;
  const auto& P = frame.patches;
  std::vector<float> weights;
  computePixelWeightsReference(frame.depth, frame.intrinsics, config, weights);
  const Eigen::Matrix3d R = frame.T_W_C.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = frame.T_W_C.block<3, 1>(0, 3);

  // Unit patch vectors.
  std::vector<double> unit(P.patchCount() * feature_dim);
  for (std::size_t p = 0; p < P.patchCount(); ++p) {
    double n2 = 0.0;
    for (int k = 0; k < feature_dim; ++k) n2 += double(P.patch(p)[k]) * P.patch(p)[k];
    for (int k = 0; k < feature_dim; ++k) unit[p * feature_dim + k] = P.patch(p)[k] / std::sqrt(n2);
  }

  std::map<int, Acc> cells;
  std::vector<double> pixel_feature(feature_dim);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float d = frame.depth.at(u, v);
      const float s = weights[static_cast<std::size_t>(v) * w + u];
      if (!isValidDepth(d, config.max_depth_m) || !(s > config.min_pixel_weight)) continue;
      const ProjectedPixel pp = projectPixel(u, v, d, frame.intrinsics, R, t, config);
      const auto cell = grid.cellAt(pp.p_W.x(), pp.p_W.y());
      if (!cell) continue;
      const BilinearTap tx = bilinearTap(u, w, P.grid_cols);
      const BilinearTap ty = bilinearTap(v, h, P.grid_rows);
      for (int k = 0; k < feature_dim; ++k) {
        auto at = [&](int r, int c) {
          return unit[(static_cast<std::size_t>(r) * P.grid_cols + c) * feature_dim + k];
        };
        pixel_feature[k] =
            (1.0 - ty.w1) * ((1.0 - tx.w1) * at(ty.i0, tx.i0) + tx.w1 * at(ty.i0, tx.i1)) +
            ty.w1 * ((1.0 - tx.w1) * at(ty.i1, tx.i0) + tx.w1 * at(ty.i1, tx.i1));
      }
      Acc& a = cells[grid.linear(*cell)];
      if (a.feature.empty()) a.feature.assign(feature_dim, 0.0);
      for (int k = 0; k < feature_dim; ++k) a.feature[k] += s * pixel_feature[k];
      a.weight += s;
      a.count += 1;
      a.obstacle = a.obstacle || pp.obstacle;
    }
  }
  // Per-cell means.
  for (auto& [index, a] : cells) {
    for (double& x : a.feature) x /= a.weight;
  }
  CellMeasurements out;
  out.feature_dim = feature_dim;
  out.camera_x_m = t.x();
  out.camera_y_m = t.y();
  const int r = std::max(0, blurHalfWidthCells(config.blur_radius_m, grid.cell_size_m));
  auto push = [&](int index, const std::vector<double>& f, double c) {
    out.cell_index.push_back(index);
    out.precision.push_back(static_cast<float>(c));
    for (double x : f) out.features.push_back(static_cast<float>(x));
    auto it = cells.find(index);
    if (it != cells.end()) {
      out.obstacle.push_back(it->second.obstacle ? 1.0f : 0.0f);
      out.obstacle_weight.push_back(static_cast<float>(it->second.weight / it->second.count));
    } else {
      out.obstacle.push_back(0.0f);
      out.obstacle_weight.push_back(0.0f);
    }
  };
  if (r == 0) {
    for (auto& [index, a] : cells) push(index, a.feature, a.weight / a.count);
    return out;
  }
  std::map<int, bool> dst;
  for (auto& [index, a] : cells) {
    const CellIndex c = grid.fromLinear(index);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const CellIndex d{c.ix + dx, c.iy + dy};
        if (grid.contains(d)) dst[grid.linear(d)] = true;
      }
  }
  for (auto& [index, unused] : dst) {
    (void)unused;
    const CellIndex d = grid.fromLinear(index);
    const double range = std::hypot(grid.centerX(d.ix) - t.x(), grid.centerY(d.iy) - t.y());
    const double sigma = blurSigmaCells(range, config.depth_factor, grid.cell_size_m);
    double ksum = 0.0;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) ksum += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
    std::vector<double> f(feature_dim, 0.0);
    double c = 0.0;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const CellIndex s{d.ix + dx, d.iy + dy};
        if (!grid.contains(s)) continue;
        auto it = cells.find(grid.linear(s));
        if (it == cells.end()) continue;
        const double a = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma)) / ksum;
        if (!(a >= config.blur_min_weight)) continue;
        c += a * it->second.weight / it->second.count;
        for (int k = 0; k < feature_dim; ++k) f[k] += a * it->second.feature[k];
      }
    if (c > 0.0 || cells.count(index)) push(index, f, c);
  }
  return out;
}

}  // namespace divnav::testing
