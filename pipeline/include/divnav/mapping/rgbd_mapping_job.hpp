#pragma once
/// @file rgbd_mapping_job.hpp
/// The `divnav map-rgbd` job: builds the belief map's geometric layers from a recorded RGB-D
/// sequence and writes them to a folder. The world frame of such a dataset is not z-up, so the job
/// first estimates a gravity-aligned map frame M (io/gravity_alignment.hpp) and integrates every
/// frame with T_M_C = T_M_W T_W_C. Patch embeddings come from the stand-in ColourPatchEncoder (no
/// vision-language model is available here), so the semantic layers are exercised but carry no
/// language meaning.
///
/// Output folder: precision.tiff, obstacle.tiff (float32, one value per cell, world +y up, see
/// io/map_layer_image.hpp), observed.png, explored.png, navigable.png (0/1 masks), map.png
/// (false colour of log(1 + precision) over observed cells, occupied cells drawn dark, cropped to
/// what was seen) and summary.json.

#include <filesystem>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/integrators/integration_config.hpp"
#include "divnav/map/map_config.hpp"

namespace divnav {

struct RgbdMappingJobOptions {
  std::string format = "slambook2";  ///< "slambook2" or "open3d".
  std::filesystem::path dir;
  std::filesystem::path out;
  BeliefMapConfig map = BeliefMapConfig::simulation();
  /// Real-sensor pixel weights (Spot / RealSense values), blur half-width 0.2 m.
  IntegrationConfig integration = [] {
    IntegrationConfig c = IntegrationConfig::realRobot();
    c.blur_radius_m = 0.2;
    return c;
  }();
  int patch_grid = 24;    ///< Stand-in encoder grid (patch_grid x patch_grid).
  int feature_dim = 768;  ///< Stand-in encoder dimension.
};

struct RgbdMappingSummary {
  int frames_total = 0;
  int frames_accepted = 0;
  int frames_rejected = 0;
  std::int64_t observed_cells = 0;
  std::int64_t explored_cells = 0;
  std::int64_t occupied_cells = 0;
  double mean_integration_ms = 0.0;
};

/// Runs the job. Errors: anything the reader, the alignment or the writers report; a frame the
/// integrator rejects is counted (frames_rejected) and logged, not fatal.
Expected<RgbdMappingSummary> runRgbdMappingJob(const RgbdMappingJobOptions& options);

}  // namespace divnav
