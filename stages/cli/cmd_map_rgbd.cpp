// `divnav map-rgbd`: the belief map's layers from a recorded RGB-D sequence, with the patch
// embeddings of an image encoder's model card (--encoder) or the stand-in colour encoder, and the
// similarity picture of a query (--query, with --text-encoder).
#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "divnav/mapping/rgbd_mapping_job.hpp"

namespace {

void setupMapRgbd(CLI::App& app) {
  static divnav::RgbdMappingJobOptions options;
  static std::string preset = "sim";
  static double blur_radius_m = -1.0;
  auto* cmd = app.add_subcommand("map-rgbd", "Build the map layers from a recorded RGB-D sequence");
  cmd->add_option("--format", options.format, "slambook2 or open3d")->required();
  cmd->add_option("--dir", options.dir, "Folder with the sequence")->required();
  cmd->add_option("--out", options.out, "Output folder (created)")->required();
  cmd->add_option("--preset", preset, "Map grid: sim (600x600 @ 0.1 m) or robot (300x300 @ 0.2 m)")
      ->check(CLI::IsMember({"sim", "robot"}));
  cmd->add_option("--blur-radius", blur_radius_m, "Blur half-width in metres (0 = off)");
  cmd->add_option("--feature-dim", options.feature_dim, "Stand-in encoder dimension")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--encoder", options.encoder_card,
                  "Model card (YAML) of the image encoder (docs/perception.md); default: the "
                  "stand-in colour encoder");
  cmd->add_option("--text-encoder", options.text_encoder_card,
                  "Model card of the text encoder in the image encoder's space (for --query)");
  cmd->add_option("--query", options.query,
                  "Text whose similarity picture is written (similarity.png / .tiff); needs "
                  "--encoder and --text-encoder");
  cmd->callback([] {
    options.map = preset == "robot" ? divnav::BeliefMapConfig::realRobot()
                                    : divnav::BeliefMapConfig::simulation();
    if (blur_radius_m >= 0.0) options.integration.blur_radius_m = blur_radius_m;
    auto result = divnav::runRgbdMappingJob(options);
    if (!result) {
      spdlog::error("map-rgbd: {}", result.status().toString());
      divnav::cli::setExitCode(1);
      return;
    }
    spdlog::info(
        "map-rgbd: {} of {} frames accepted, {} observed / {} explored / {} occupied cells, "
        "{:.1f} ms encoding + {:.1f} ms integration per frame; wrote {}",
        result->frames_accepted, result->frames_total, result->observed_cells,
        result->explored_cells, result->occupied_cells, result->mean_encode_ms,
        result->mean_integration_ms, options.out.string());
    if (!options.query.empty()) {
      spdlog::info("map-rgbd: query '{}': largest similarity {:.3f} (similarity.png)",
                   options.query, result->max_similarity);
    }
  });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupMapRgbd);
