#pragma once
/// @file rgbd_mapping_job.hpp
/// The `divnav map-rgbd` job: builds the belief map's geometric layers from a recorded RGB-D
/// sequence and writes them to a folder. The world frame of such a dataset is not z-up, so the job
/// first estimates a gravity-aligned map frame M (io/gravity_alignment.hpp) and integrates every
/// frame with T_M_C = T_M_W T_W_C. Patch embeddings come from the image encoder of a model card
/// (`encoder_card`, models/model_loader.hpp: e.g. a TorchScript CLIP / SED export), or, without
/// one, from the stand-in ColourPatchEncoder, whose semantic layers carry no language meaning.
/// With a text encoder card and a query the similarity of the query over the map is written too.
///
/// Output folder: precision.tiff, obstacle.tiff (float32, one value per cell, world +y up, see
/// io/map_layer_image.hpp), observed.png, explored.png, navigable.png (0/1 masks), map.png
/// (false colour of log(1 + precision) over observed cells, occupied cells drawn dark, cropped to
/// what was seen) and summary.json; with a query also similarity.tiff (S = dot(F, q) per cell, 0
/// where unobserved) and similarity.png (its false colour over observed cells, the same crop).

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
  int feature_dim = 768;  ///< Stand-in encoder dimension (a card's encoder brings its own).
  /// Model card of the image encoder (kind image_encoder); empty: the stand-in encoder.
  std::string encoder_card;
  /// Model card of the text encoder (kind text_encoder, the image encoder's space); needed by
  /// `query`.
  std::string text_encoder_card;
  /// Text whose similarity picture is written (needs encoder_card and text_encoder_card).
  std::string query;
};

struct RgbdMappingSummary {
  int frames_total = 0;
  int frames_accepted = 0;
  int frames_rejected = 0;
  std::int64_t observed_cells = 0;
  std::int64_t explored_cells = 0;
  std::int64_t occupied_cells = 0;
  double mean_integration_ms = 0.0;
  double mean_encode_ms = 0.0;  ///< Per accepted frame, the image encoder.
  /// With a query: the largest similarity over observed cells (0 if none was observed).
  float max_similarity = 0.0f;
};

/// Runs the job. Errors: anything the reader, the alignment, the model loader (a card that
/// cannot be loaded, or a TorchScript card in a build without the component: kUnavailable) or
/// the writers report; a query without both cards, or a text encoder whose dimension differs from
/// the image encoder's (kInvalidArgument). A frame the encoder or the integrator rejects is
/// counted (frames_rejected) and logged, not fatal.
Expected<RgbdMappingSummary> runRgbdMappingJob(const RgbdMappingJobOptions& options);

}  // namespace divnav
