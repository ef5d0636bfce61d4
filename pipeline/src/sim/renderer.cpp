// SIMULATION ONLY: ray casting renderer of simulated scenes.
#include "divnav/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "divnav/core/rigid_pose.hpp"
#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {
namespace {

std::array<float, 3> namedColour(const std::string& name, bool& found) {
  struct Named {
    const char* name;
    float r, g, b;
  };
  static const Named table[] = {
      {"red", 0.80f, 0.15f, 0.12f},    {"blue", 0.15f, 0.30f, 0.80f},
      {"green", 0.20f, 0.62f, 0.25f},  {"yellow", 0.92f, 0.82f, 0.20f},
      {"white", 0.92f, 0.92f, 0.90f},  {"black", 0.12f, 0.12f, 0.13f},
      {"grey", 0.52f, 0.53f, 0.55f},   {"brown", 0.50f, 0.32f, 0.18f},
      {"orange", 0.95f, 0.55f, 0.12f}, {"pink", 0.95f, 0.60f, 0.72f},
      {"beige", 0.85f, 0.78f, 0.62f},  {"purple", 0.50f, 0.25f, 0.62f},
  };
  for (const auto& n : table) {
    if (name == n.name) {
      found = true;
      return {n.r, n.g, n.b};
    }
  }
  found = false;
  return {0.6f, 0.6f, 0.6f};
}

std::array<float, 3> instanceColour(const Scene& scene, const Instance& inst) {
  bool found = false;
  if (inst.category == "floor") {
    return inst.attributes.material == "ceramic" ? std::array<float, 3>{0.78f, 0.76f, 0.72f}
                                                 : std::array<float, 3>{0.62f, 0.47f, 0.32f};
  }
  if (inst.category == "ceiling") return {0.95f, 0.95f, 0.95f};
  if (inst.category == "wall") {
    // Pale tint per room type so rooms can be told apart in pictures.
    static const std::array<float, 3> tints[] = {{0.90f, 0.88f, 0.82f}, {0.93f, 0.86f, 0.78f},
                                                 {0.86f, 0.92f, 0.86f}, {0.82f, 0.89f, 0.95f},
                                                 {0.92f, 0.84f, 0.90f}, {0.88f, 0.88f, 0.93f}};
    const Room* room =
        inst.room_id >= 0 ? &scene.rooms[static_cast<std::size_t>(inst.room_id)] : nullptr;
    return room != nullptr ? tints[static_cast<int>(room->type)] : tints[0];
  }
  auto c = namedColour(inst.attributes.colour, found);
  if (found) return c;
  // Category colour from its name's hash.
  const std::uint64_t h = fnv1a64(inst.category);
  return {0.3f + 0.6f * static_cast<float>(h & 0xff) / 255.0f,
          0.3f + 0.6f * static_cast<float>((h >> 8) & 0xff) / 255.0f,
          0.3f + 0.6f * static_cast<float>((h >> 16) & 0xff) / 255.0f};
}

}  // namespace

Status RendererConfig::validate() const {
  if (Status s = camera.validate(); !s) return s;
  if (!std::isfinite(depth_noise_std_per_m) || depth_noise_std_per_m < 0.0 ||
      depth_noise_std_per_m > 0.5) {
    return {ErrorCode::kInvalidArgument, "depth_noise_std_per_m must be in [0, 0.5]"};
  }
  if (!std::isfinite(dropout_probability) || dropout_probability < 0.0 ||
      dropout_probability > 1.0) {
    return {ErrorCode::kInvalidArgument, "dropout_probability must be in [0, 1]"};
  }
  if (!std::isfinite(grid_cell_m) || grid_cell_m < 0.05 || grid_cell_m > 10.0) {
    return {ErrorCode::kInvalidArgument, "grid_cell_m must be in [0.05, 10] m"};
  }
  return Status::ok();
}

Expected<Renderer> Renderer::create(const Scene& scene, const RendererConfig& config) {
  if (Status s = config.validate(); !s) return s;
  if (scene.instances.empty()) {
    return Status{ErrorCode::kInvalidArgument, "cannot render an empty scene"};
  }
  if (Status s = scene.validate(); !s) return s;
  Renderer r(scene, config);
  r.build();
  return r;
}

Renderer::Renderer(const Scene& scene, const RendererConfig& config)
    : scene_(&scene), config_(config), cell_m_(config.grid_cell_m) {}

void Renderer::build() {
  const Box b = scene_->bounds();
  grid_x0_ = b.min_m.x() - 1e-3;
  grid_y0_ = b.min_m.y() - 1e-3;
  cells_x_ = std::max(1, static_cast<int>(std::ceil((b.max_m.x() + 1e-3 - grid_x0_) / cell_m_)));
  cells_y_ = std::max(1, static_cast<int>(std::ceil((b.max_m.y() + 1e-3 - grid_y0_) / cell_m_)));
  for (const auto& inst : scene_->instances) {
    for (const auto& p : inst.parts) {
      Prim prim{};
      for (int k = 0; k < 3; ++k) {
        prim.min[k] = static_cast<float>(p.min_m[k]);
        prim.max[k] = static_cast<float>(p.max_m[k]);
      }
      prim.id = inst.id;
      prims_.push_back(prim);
    }
  }
  const auto cellRange = [&](const Prim& p, int& ix0, int& iy0, int& ix1, int& iy1) {
    ix0 =
        std::clamp(static_cast<int>(std::floor((p.min[0] - grid_x0_) / cell_m_)), 0, cells_x_ - 1);
    ix1 =
        std::clamp(static_cast<int>(std::floor((p.max[0] - grid_x0_) / cell_m_)), 0, cells_x_ - 1);
    iy0 =
        std::clamp(static_cast<int>(std::floor((p.min[1] - grid_y0_) / cell_m_)), 0, cells_y_ - 1);
    iy1 =
        std::clamp(static_cast<int>(std::floor((p.max[1] - grid_y0_) / cell_m_)), 0, cells_y_ - 1);
  };
  const std::size_t n_cells = static_cast<std::size_t>(cells_x_) * cells_y_;
  std::vector<std::uint32_t> counts(n_cells + 1, 0);
  for (const auto& p : prims_) {
    int ix0, iy0, ix1, iy1;
    cellRange(p, ix0, iy0, ix1, iy1);
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) ++counts[static_cast<std::size_t>(iy) * cells_x_ + ix];
    }
  }
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] = cell_start_[c] + counts[c];
  cell_prims_.assign(cell_start_.back(), 0);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::uint32_t i = 0; i < prims_.size(); ++i) {
    int ix0, iy0, ix1, iy1;
    cellRange(prims_[i], ix0, iy0, ix1, iy1);
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        cell_prims_[fill[static_cast<std::size_t>(iy) * cells_x_ + ix]++] = i;
      }
    }
  }
  mailbox_.assign(prims_.size(), 0);
  colours_.assign(scene_->instances.size() + 1, {0.0f, 0.0f, 0.0f});
  for (const auto& inst : scene_->instances) colours_[inst.id] = instanceColour(*scene_, inst);

  const CameraIntrinsics k = config_.camera.intrinsics();
  ray_dirs_C_.resize(static_cast<std::size_t>(k.width_px) * k.height_px * 3);
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      float* d = &ray_dirs_C_[(static_cast<std::size_t>(v) * k.width_px + u) * 3];
      d[0] = static_cast<float>((u - k.cx_px) / k.fx_px);
      d[1] = static_cast<float>((v - k.cy_px) / k.fy_px);
      d[2] = 1.0f;
    }
  }
}

std::array<float, 3> Renderer::baseColour(std::uint32_t id) const {
  return id < colours_.size() ? colours_[id] : std::array<float, 3>{0.0f, 0.0f, 0.0f};
}

bool Renderer::trace(const float o[3], const float d[3], float t_max, RayHit& hit) {
  // New mailbox stamp; on wrap-around clear the mailboxes.
  if (++ray_counter_ == 0) {
    std::fill(mailbox_.begin(), mailbox_.end(), 0u);
    ray_counter_ = 1;
  }
  const std::uint32_t stamp = ray_counter_;
  float inv[3];
  for (int k = 0; k < 3; ++k) {
    const float dk = std::abs(d[k]) < 1e-12f ? (d[k] < 0 ? -1e-12f : 1e-12f) : d[k];
    inv[k] = 1.0f / dk;
  }
  // Clip the ray to the grid's xy extent.
  const float gx0 = static_cast<float>(grid_x0_), gy0 = static_cast<float>(grid_y0_);
  const float gx1 = gx0 + static_cast<float>(cells_x_ * cell_m_);
  const float gy1 = gy0 + static_cast<float>(cells_y_ * cell_m_);
  float t_enter = 0.0f, t_exit = t_max;
  {
    const float ax = (gx0 - o[0]) * inv[0], bx = (gx1 - o[0]) * inv[0];
    const float ay = (gy0 - o[1]) * inv[1], by = (gy1 - o[1]) * inv[1];
    t_enter = std::max({t_enter, std::min(ax, bx), std::min(ay, by)});
    t_exit = std::min({t_exit, std::max(ax, bx), std::max(ay, by)});
    if (t_enter > t_exit) return false;
  }
  const float cell = static_cast<float>(cell_m_);
  const float px = o[0] + t_enter * d[0], py = o[1] + t_enter * d[1];
  int ix = std::clamp(static_cast<int>(std::floor((px - gx0) / cell)), 0, cells_x_ - 1);
  int iy = std::clamp(static_cast<int>(std::floor((py - gy0) / cell)), 0, cells_y_ - 1);
  const int step_x = d[0] >= 0 ? 1 : -1, step_y = d[1] >= 0 ? 1 : -1;
  const float next_bx = gx0 + (ix + (step_x > 0 ? 1 : 0)) * cell;
  const float next_by = gy0 + (iy + (step_y > 0 ? 1 : 0)) * cell;
  float t_next_x = (next_bx - o[0]) * inv[0];
  float t_next_y = (next_by - o[1]) * inv[1];
  const float dt_x = cell * std::abs(inv[0]), dt_y = cell * std::abs(inv[1]);

  float best_t = std::numeric_limits<float>::infinity();
  std::uint32_t best_prim = 0;
  int best_axis = 2;
  bool found = false;
  while (true) {
    const std::size_t c = static_cast<std::size_t>(iy) * cells_x_ + ix;
    for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const std::uint32_t pi = cell_prims_[k];
      if (mailbox_[pi] == stamp) continue;
      mailbox_[pi] = stamp;
      const Prim& p = prims_[pi];
      float t0 = 0.0f, t1 = best_t;
      int axis = -1;
      bool miss = false;
      for (int a = 0; a < 3; ++a) {
        float ta = (p.min[a] - o[a]) * inv[a];
        float tb = (p.max[a] - o[a]) * inv[a];
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) {
          t0 = ta;
          axis = a;
        }
        if (tb < t1) t1 = tb;
        if (t0 > t1) {
          miss = true;
          break;
        }
      }
      // axis < 0: the origin is inside the box on every axis; ignore such boxes.
      if (miss || axis < 0 || t0 > t_max) continue;
      if (t0 < best_t) {
        best_t = t0;
        best_prim = pi;
        best_axis = axis;
        found = true;
      }
    }
    const float t_cell_exit = std::min(t_next_x, t_next_y);
    if (found && best_t <= t_cell_exit) break;
    if (t_cell_exit > t_exit) break;
    if (t_next_x < t_next_y) {
      ix += step_x;
      t_next_x += dt_x;
      if (ix < 0 || ix >= cells_x_) break;
    } else {
      iy += step_y;
      t_next_y += dt_y;
      if (iy < 0 || iy >= cells_y_) break;
    }
  }
  if (!found) return false;
  hit.t = best_t;
  hit.instance_id = prims_[best_prim].id;
  hit.axis = best_axis;
  hit.positive_face = d[best_axis] < 0.0f;  // entering through the face the ray points against
  return true;
}

bool Renderer::castRay(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& direction_W,
                       double t_max, RayHit& hit) {
  const float o[3] = {static_cast<float>(origin_W.x()), static_cast<float>(origin_W.y()),
                      static_cast<float>(origin_W.z())};
  const float d[3] = {static_cast<float>(direction_W.x()), static_cast<float>(direction_W.y()),
                      static_cast<float>(direction_W.z())};
  return trace(o, d, static_cast<float>(t_max), hit);
}

Status Renderer::render(const Eigen::Matrix4d& T_W_C, SimFrame& out) {
  if (Status s = validateRigidTransform(T_W_C); !s) return s;
  const CameraIntrinsics k = config_.camera.intrinsics();
  const std::size_t n = static_cast<std::size_t>(k.width_px) * k.height_px;
  out.width_px = k.width_px;
  out.height_px = k.height_px;
  out.depth_m.resize(n);
  out.instance_id.resize(n);
  out.rgb.resize(n * 3);
  out.intrinsics = k;
  out.T_W_C = T_W_C;
  out.frame_index = frames_rendered_++;

  const Eigen::Matrix3f R = T_W_C.topLeftCorner<3, 3>().cast<float>();
  const float o[3] = {static_cast<float>(T_W_C(0, 3)), static_cast<float>(T_W_C(1, 3)),
                      static_cast<float>(T_W_C(2, 3))};
  const float max_depth = static_cast<float>(config_.camera.max_depth_m);
  const bool noisy = config_.depth_noise_std_per_m > 0.0 || config_.dropout_probability > 0.0;
  SimRandom rng(deriveSeed(config_.noise_seed ^ splitMix64(out.frame_index), "depth"));
  // Light from above and slightly to the side (world frame), Lambert shading.
  const float light[3] = {0.35f, 0.25f, 0.90f};
  const float light_norm =
      std::sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
  constexpr float kFarT = 100.0f;
  for (std::size_t i = 0; i < n; ++i) {
    const float* dc = &ray_dirs_C_[i * 3];
    float d[3];
    for (int r = 0; r < 3; ++r) d[r] = R(r, 0) * dc[0] + R(r, 1) * dc[1] + R(r, 2) * dc[2];
    RayHit hit;
    std::uint8_t* px = &out.rgb[i * 3];
    if (!trace(o, d, kFarT, hit)) {
      out.depth_m[i] = std::numeric_limits<float>::infinity();
      out.instance_id[i] = 0;
      px[0] = px[1] = px[2] = 0;
      continue;
    }
    // t is the depth along the optical axis because the camera-frame direction has z = 1.
    float depth = static_cast<float>(hit.t);
    out.instance_id[i] = hit.instance_id;
    const float normal_sign = hit.positive_face ? 1.0f : -1.0f;
    const float lambert = std::max(0.0f, normal_sign * light[hit.axis] / light_norm);
    const float shade = (0.45f + 0.55f * lambert) * (1.0f - 0.025f * std::min(depth, 10.0f));
    const auto& base = colours_[hit.instance_id];
    for (int ch = 0; ch < 3; ++ch) {
      px[ch] = static_cast<std::uint8_t>(std::clamp(base[ch] * shade * 255.0f, 0.0f, 255.0f));
    }
    if (noisy) {
      if (rng.bernoulli(config_.dropout_probability)) {
        depth = 0.0f;
      } else if (config_.depth_noise_std_per_m > 0.0) {
        depth += static_cast<float>(config_.depth_noise_std_per_m * depth * rng.gaussian());
        depth = std::max(depth, 1e-3f);
      }
    }
    out.depth_m[i] = depth > max_depth ? std::numeric_limits<float>::infinity() : depth;
  }
  return Status::ok();
}

}  // namespace divnav::sim
