#include "divnav/mapping/rgbd_mapping_job.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "divnav/io/gravity_alignment.hpp"
#include "divnav/io/map_layer_image.hpp"
#include "divnav/io/rgbd_sequence.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/mapping/mapper.hpp"
#include "divnav/perception/colour_patch_encoder.hpp"

namespace divnav {

Expected<RgbdMappingSummary> runRgbdMappingJob(const RgbdMappingJobOptions& options) {
  auto format = io::parseRgbdFormat(options.format);
  if (!format) return format.status();
  auto sequence = io::RgbdSequence::open(*format, options.dir);
  if (!sequence) return sequence.status();
  std::error_code ec;
  std::filesystem::create_directories(options.out, ec);
  if (ec)
    return Status{ErrorCode::kIo, "cannot create " + options.out.string() + ": " + ec.message()};

  std::vector<io::RgbdFrameData> frames(sequence->size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (Status s = sequence->readFrame(i, &frames[i]); !s) return s;
  }
  auto alignment = io::estimateGravityAlignment(std::span<const io::RgbdFrameData>(frames));
  if (!alignment) return alignment.status();
  spdlog::info("map-rgbd: {} frames from {} ({}); floor {} (inliers {}, rms {:.3f} m)",
               frames.size(), options.dir.string(), options.format,
               alignment->floor_from_plane ? "plane" : "percentile", alignment->floor_inliers,
               alignment->floor_rms_m);

  MapperConfig mc;
  mc.map = options.map;
  mc.map.feature_dim = options.feature_dim;
  mc.integration = options.integration;
  mc.integration.floor_z_m = 0.0;  // the alignment puts the floor at z = 0 in M
  mc.footprint_bonus = 0.0f;       // a recording: the first frame is not the robot's footprint
  auto mapper = Mapper::create(mc);
  if (!mapper) return mapper.status();
  const BeliefMap& map = mapper->map();
  ColourPatchEncoder encoder(options.patch_grid, options.patch_grid, options.feature_dim);
  PatchGrid patches;
  RgbdMappingSummary summary;
  summary.frames_total = static_cast<int>(frames.size());
  double total_ms = 0.0;
  for (const auto& f : frames) {
    if (Status s = encoder.encode({f.rgbView(), {}}, patches); !s) {
      ++summary.frames_rejected;
      spdlog::warn("map-rgbd: frame {} rejected by the encoder: {}", f.index, s.toString());
      continue;
    }
    FrameInput in;
    in.depth = f.depthView();
    in.intrinsics = f.intrinsics;
    in.T_W_C = alignment->T_M_W * f.T_W_C;
    in.patches = patches.view();
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = mapper->integrateFrame(in);
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!s) {
      ++summary.frames_rejected;
      spdlog::warn("map-rgbd: frame {} rejected: {}", f.index, s.toString());
      continue;
    }
    ++summary.frames_accepted;
  }
  if (summary.frames_accepted > 0) summary.mean_integration_ms = total_ms / summary.frames_accepted;

  const MapCounts counts = map.counts();
  summary.observed_cells = counts.observed;
  summary.explored_cells = counts.explored;
  summary.occupied_cells = counts.occupied;

  const auto& g = map.grid();
  std::vector<float> precision, obstacle;
  map.densePrecision(precision);
  map.denseObstacle(obstacle);
  ExplorationLayers layers;
  computeExplorationLayers(map, layers);
  const auto& out = options.out;
  for (Status s :
       {io::writeFloatGridTiff(out / "precision.tiff", precision.data(), g.size_x, g.size_y),
        io::writeFloatGridTiff(out / "obstacle.tiff", obstacle.data(), g.size_x, g.size_y),
        io::writeMaskPng(out / "observed.png", layers.observed.data(), g.size_x, g.size_y),
        io::writeMaskPng(out / "explored.png", layers.explored.data(), g.size_x, g.size_y),
        io::writeMaskPng(out / "navigable.png", layers.navigable.data(), g.size_x, g.size_y)}) {
    if (!s) return s;
  }
  // The picture: log(1 + c) over observed cells, occupied cells drawn at the bottom of the scale,
  // cropped to what was seen.
  const io::GridBox box = io::boundingBoxOfMask(layers.observed.data(), g.size_x, g.size_y, 5);
  if (!box.empty()) {
    std::vector<float> picture(precision.size());
    for (std::size_t i = 0; i < picture.size(); ++i) {
      picture[i] = layers.occupied[i] ? -1.0f : std::log1p(precision[i]);
    }
    auto crop = io::cropToBoundingBox(picture.data(), g.size_x, g.size_y, box);
    auto crop_mask = io::cropToBoundingBox(layers.observed.data(), g.size_x, g.size_y, box);
    if (!crop) return crop.status();
    if (!crop_mask) return crop_mask.status();
    io::FalseColourOptions colour;
    colour.pixels_per_cell = std::max(1, 400 / std::max(box.size_x, box.size_y));
    if (Status s = io::writeFalseColourPng(out / "map.png", crop->data(), box.size_x, box.size_y,
                                           crop_mask->data(), colour);
        !s) {
      return s;
    }
  }
  nlohmann::json j;
  j["dataset"] = {{"format", options.format}, {"dir", options.dir.string()}};
  j["cell_size_m"] = g.cell_size_m;
  j["grid_size"] = {g.size_x, g.size_y};
  j["feature_dim"] = options.feature_dim;
  j["patch_encoder"] =
      "stand-in colour statistics (ColourPatchEncoder), not a vision-language model";
  j["frames"] = {{"total", summary.frames_total},
                 {"accepted", summary.frames_accepted},
                 {"rejected", summary.frames_rejected}};
  j["cells"] = {{"observed", summary.observed_cells},
                {"explored", summary.explored_cells},
                {"occupied", summary.occupied_cells},
                {"allocated_tiles", counts.allocated_tiles}};
  j["map_memory_bytes"] = map.memoryBytes();
  j["mean_integration_ms"] = summary.mean_integration_ms;
  j["gravity_alignment"] = {{"floor_from_plane", alignment->floor_from_plane},
                            {"floor_inliers", alignment->floor_inliers},
                            {"floor_rms_m", alignment->floor_rms_m},
                            {"camera_height_m", alignment->camera_height_m}};
  j["integration"] = mc.integration.describe();
  j["map"] = mc.map.describe();
  std::ofstream(out / "summary.json") << j.dump(2) << "\n";
  return summary;
}

}  // namespace divnav
