#pragma once
/// @file yolo_reference.hpp
/// The tests' plain reference of raw YOLO head decode + NMS (issue 18), written independently of
/// pipeline/src/models/yolo_decode.cpp: double precision, logical tensors (v8 logical[a][c],
/// anchor-major over the levels in stride order; v7 logical[level][anchor][y][x][field]) and
/// the test's own packing into the model layouts.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "divnav/models/yolo_decode.hpp"

namespace divnav::models::yolo_reference {

struct RefBox {
  int cls;
  double score;
  double x0, y0, x1, y1;
  int anchor;
};

inline double refSigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

inline double refIou(const RefBox& a, const RefBox& b) {
  const double ix = std::max(0.0, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const double iy = std::max(0.0, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  const double inter = ix * iy;
  const double uni = (a.x1 - a.x0) * (a.y1 - a.y0) + (b.x1 - b.x0) * (b.y1 - b.y0) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

// Greedy NMS over all candidates at once (only same-class kept boxes suppress), then order,
// cut, map and clip.
inline std::vector<RefBox> refFinish(std::vector<RefBox> cands, const YoloDecodeConfig& c,
                                     const InputTransform& t, int w, int h) {
  std::stable_sort(cands.begin(), cands.end(), [](const RefBox& a, const RefBox& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.anchor < b.anchor;
  });
  std::vector<RefBox> kept;
  for (const RefBox& b : cands) {
    bool ok = true;
    for (const RefBox& k : kept)
      if (k.cls == b.cls && refIou(k, b) > c.nms_iou) ok = false;
    if (ok) kept.push_back(b);
  }
  std::stable_sort(kept.begin(), kept.end(), [](const RefBox& a, const RefBox& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.cls != b.cls) return a.cls < b.cls;
    return a.anchor < b.anchor;
  });
  if (kept.size() > static_cast<std::size_t>(c.max_detections)) kept.resize(c.max_detections);
  std::vector<RefBox> out;
  for (RefBox b : kept) {
    b.x0 = std::clamp((b.x0 - t.pad_x_px) / t.scale_x, 0.0, double(w));
    b.x1 = std::clamp((b.x1 - t.pad_x_px) / t.scale_x, 0.0, double(w));
    b.y0 = std::clamp((b.y0 - t.pad_y_px) / t.scale_y, 0.0, double(h));
    b.y1 = std::clamp((b.y1 - t.pad_y_px) / t.scale_y, 0.0, double(h));
    if (b.x1 > b.x0 && b.y1 > b.y0) out.push_back(b);
  }
  return out;
}

inline std::vector<RefBox> refDecodeV8(const std::vector<std::vector<double>>& logical,
                                       const YoloDecodeConfig& c,
                                       const std::vector<std::uint8_t>& mask,
                                       const InputTransform& t, int w, int h) {
  std::vector<RefBox> cands;
  int a = 0;
  for (const int s : c.strides) {
    for (int y = 0; y < c.input_height_px / s; ++y) {
      for (int x = 0; x < c.input_width_px / s; ++x, ++a) {
        const std::vector<double>& v = logical[a];
        int best = -1;
        double best_score = -1;
        for (int k = 0; k < c.num_classes; ++k) {
          if (!mask.empty() && !mask[k]) continue;
          const double sc = c.logits ? refSigmoid(v[4 * c.reg_max + k]) : v[4 * c.reg_max + k];
          if (sc > best_score) {
            best = k;
            best_score = sc;
          }
        }
        if (best < 0 || best_score < c.score_threshold) continue;
        double d[4];
        for (int side = 0; side < 4; ++side) {
          if (c.reg_max == 1) {  // no DFL: the distance itself
            d[side] = v[side];
            continue;
          }
          double z = 0, e = 0;
          for (int j = 0; j < c.reg_max; ++j) {
            const double p = std::exp(v[side * c.reg_max + j]);
            z += p;
            e += j * p;
          }
          d[side] = e / z;
        }
        const double cx = x + 0.5, cy = y + 0.5;
        cands.push_back({best, best_score, (cx - d[0]) * s, (cy - d[1]) * s, (cx + d[2]) * s,
                         (cy + d[3]) * s, a});
      }
    }
  }
  return refFinish(cands, c, t, w, h);
}

using V7Logical = std::vector<std::vector<std::vector<std::vector<std::vector<double>>>>>;

inline std::vector<RefBox> refDecodeV7(const V7Logical& logical, const YoloDecodeConfig& c,
                                       const std::vector<std::uint8_t>& mask,
                                       const InputTransform& t, int w, int h) {
  std::vector<RefBox> cands;
  int index = 0;
  for (std::size_t l = 0; l < c.strides.size(); ++l) {
    const double s = c.strides[l];
    for (std::size_t an = 0; an < c.anchors[l].size(); ++an) {
      for (int y = 0; y < c.input_height_px / c.strides[l]; ++y) {
        for (int x = 0; x < c.input_width_px / c.strides[l]; ++x, ++index) {
          const std::vector<double>& f = logical[l][an][y][x];
          std::vector<double> p(f.size());
          for (std::size_t i = 0; i < f.size(); ++i) p[i] = c.logits ? refSigmoid(f[i]) : f[i];
          int best = -1;
          double best_score = -1;
          for (int k = 0; k < c.num_classes; ++k) {
            if (!mask.empty() && !mask[k]) continue;
            if (p[4] * p[5 + k] > best_score) {
              best = k;
              best_score = p[4] * p[5 + k];
            }
          }
          if (best < 0 || best_score < c.score_threshold) continue;
          const double cx = (p[0] * 2 - 0.5 + x) * s, cy = (p[1] * 2 - 0.5 + y) * s;
          const double bw = std::pow(p[2] * 2, 2) * c.anchors[l][an][0];
          const double bh = std::pow(p[3] * 2, 2) * c.anchors[l][an][1];
          cands.push_back(
              {best, best_score, cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2, index});
        }
      }
    }
  }
  return refFinish(cands, c, t, w, h);
}

// Packing of logical heads into the model's tensors (written separately from the decoder's
// indexing).
inline std::vector<float> packV8Concat(const std::vector<std::vector<double>>& logical) {
  const std::size_t a_count = logical.size(), channels = logical[0].size();
  std::vector<float> t(a_count * channels);
  for (std::size_t ch = 0; ch < channels; ++ch)
    for (std::size_t a = 0; a < a_count; ++a) t[ch * a_count + a] = float(logical[a][ch]);
  return t;
}

inline std::vector<std::vector<float>> packV8Levels(const std::vector<std::vector<double>>& logical,
                                                    const YoloDecodeConfig& c) {
  std::vector<std::vector<float>> out;
  std::size_t first = 0;
  for (const int s : c.strides) {
    const std::size_t cells = std::size_t(c.input_height_px / s) * (c.input_width_px / s);
    std::vector<float> t(cells * logical[0].size());
    for (std::size_t ch = 0; ch < logical[0].size(); ++ch)
      for (std::size_t i = 0; i < cells; ++i) t[ch * cells + i] = float(logical[first + i][ch]);
    out.push_back(std::move(t));
    first += cells;
  }
  return out;
}

inline std::vector<float> packV7(
    const std::vector<std::vector<std::vector<std::vector<double>>>>& lvl, bool channels_last) {
  const std::size_t na = lvl.size(), h = lvl[0].size(), w = lvl[0][0].size(),
                    nf = lvl[0][0][0].size();
  std::vector<float> t(na * h * w * nf);
  for (std::size_t a = 0; a < na; ++a)
    for (std::size_t y = 0; y < h; ++y)
      for (std::size_t x = 0; x < w; ++x)
        for (std::size_t f = 0; f < nf; ++f) {
          const std::size_t i =
              channels_last ? (((a * h + y) * w + x) * nf + f) : (((a * nf + f) * h + y) * w + x);
          t[i] = float(lvl[a][y][x][f]);
        }
  return t;
}

}  // namespace divnav::models::yolo_reference
