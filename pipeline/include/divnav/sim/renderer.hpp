#pragma once
/// @file renderer.hpp
/// SIMULATION ONLY. Ray casting renderer for simulated scenes: every box of every instance
/// (walls, floors, ceilings, furniture, objects) is intersected exactly; a uniform 2D grid over the
/// floor plan, walked with a 3D-DDA in xy, keeps the boxes tested per ray small.
///
/// Output per pixel: depth along the optical axis (metres), the id of the instance hit, and an RGB
/// colour (per-instance base colour from its colour attribute or category, Lambert shading by face
/// normal). Optional seeded depth noise (std proportional to depth) and dropouts (depth 0).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/sim_camera.hpp"
#include "divnav/sim/sim_frame.hpp"

namespace divnav::sim {

struct RendererConfig {
  SimCameraConfig camera;
  double depth_noise_std_per_m = 0.0;  ///< Depth noise std = this * depth (0 = off).
  double dropout_probability = 0.0;    ///< Per-pixel chance of no reading (0 = off).
  std::uint64_t noise_seed = 1;
  double grid_cell_m = 0.5;  ///< Acceleration grid cell size.

  Status validate() const;
};

/// Nearest intersection of a ray with the scene.
struct RayHit {
  double t = 0.0;  ///< Ray parameter of the hit: point = origin + t * direction.
  std::uint32_t instance_id = 0;
  int axis = 2;               ///< Axis of the face normal (0 x, 1 y, 2 z).
  bool positive_face = true;  ///< Normal along +axis (true) or -axis.
};

class Renderer {
 public:
  /// Builds the acceleration grid. The scene must outlive the renderer.
  static Expected<Renderer> create(const Scene& scene, const RendererConfig& config);

  const RendererConfig& config() const noexcept { return config_; }

  /// Renders the view of a camera at T_W_C into `out` (resized on first use, reused after: no
  /// allocation in steady state). kBadPose if T_W_C is not rigid (out unchanged).
  /// NOT thread safe (scratch state, frame counter).
  Status render(const Eigen::Matrix4d& T_W_C, SimFrame& out);

  /// Nearest hit with t in (0, t_max] along origin + t * direction (direction need not be unit).
  /// NOT thread safe (shares the per-primitive mailbox scratch with render()).
  bool castRay(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& direction_W, double t_max,
               RayHit& hit);

  /// The RGB base colour used for an instance (before shading).
  std::array<float, 3> baseColour(std::uint32_t instance_id) const;

 private:
  struct Prim {
    float min[3];
    float max[3];
    std::uint32_t id;
  };
  Renderer(const Scene& scene, const RendererConfig& config);
  void build();
  bool trace(const float o[3], const float d[3], float t_max, RayHit& hit);

  const Scene* scene_ = nullptr;
  RendererConfig config_;
  std::vector<Prim> prims_;
  std::vector<std::uint32_t> cell_start_;  ///< CSR offsets, cells_x_ * cells_y_ + 1.
  std::vector<std::uint32_t> cell_prims_;
  std::vector<std::uint32_t> mailbox_;  ///< Last ray that tested each primitive.
  std::uint32_t ray_counter_ = 0;
  double grid_x0_ = 0.0, grid_y0_ = 0.0, cell_m_ = 0.5;
  int cells_x_ = 0, cells_y_ = 0;
  std::vector<std::array<float, 3>> colours_;  ///< Per instance id (index 0 unused).
  std::vector<float> ray_dirs_C_;              ///< 3 per pixel, z = 1.
  std::uint64_t frames_rendered_ = 0;
};

}  // namespace divnav::sim
