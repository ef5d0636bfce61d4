#include "divnav/mapping/rgbd_mapping_job.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "divnav/io/gravity_alignment.hpp"
#include "divnav/io/map_layer_image.hpp"
#include "divnav/io/rgbd_sequence.hpp"
#include "divnav/map/exploration_layers.hpp"
#include "divnav/mapping/mapper.hpp"
#include "divnav/models/model_loader.hpp"
#include "divnav/perception/colour_patch_encoder.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav {

namespace {

/// The models of the job: the image encoder (a card's or the stand-in) and, for a query, its
/// unit text embedding. Loaded before any frame is read, so a bad card fails fast.
struct JobModels {
  std::unique_ptr<PatchEncoder> encoder;
  std::string encoder_name;
  std::vector<float> query_embedding;
};

/// Writes `values` (size_x x size_y cells), cropped to `box`, as a false-colour PNG at `path`:
/// only the cells `observed` marks are coloured; about 400 pixels along the longer side.
Status writeCroppedPicture(const std::filesystem::path& path, const float* values,
                           const std::uint8_t* observed, int size_x, int size_y,
                           const io::GridBox& box) {
  auto crop = io::cropToBoundingBox(values, size_x, size_y, box);
  auto crop_mask = io::cropToBoundingBox(observed, size_x, size_y, box);
  if (!crop) return crop.status();
  if (!crop_mask) return crop_mask.status();
  io::FalseColourOptions colour;
  colour.pixels_per_cell = std::max(1, 400 / std::max(box.size_x, box.size_y));
  return io::writeFalseColourPng(path, crop->data(), box.size_x, box.size_y, crop_mask->data(),
                                 colour);
}

Expected<JobModels> loadJobModels(const RgbdMappingJobOptions& options) {
  JobModels m;
  if (!options.query.empty() &&
      (options.encoder_card.empty() || options.text_encoder_card.empty())) {
    return Status{ErrorCode::kInvalidArgument,
                  "a query needs an image encoder card and a text encoder card in the same "
                  "embedding space (--encoder CARD --text-encoder CARD); the stand-in colour "
                  "encoder has no language space"};
  }
  if (options.encoder_card.empty()) {
    m.encoder = std::make_unique<ColourPatchEncoder>(options.patch_grid, options.patch_grid,
                                                     options.feature_dim);
    m.encoder_name = "stand-in colour statistics (ColourPatchEncoder), not a vision-language model";
  } else {
    auto enc = models::loadPatchEncoder(options.encoder_card);
    if (!enc) return enc.status();
    m.encoder = std::move(*enc);
    m.encoder_name = "model card " + options.encoder_card;
  }
  if (!options.query.empty()) {
    auto text = models::loadTextEncoder(options.text_encoder_card);
    if (!text) return text.status();
    if ((*text)->dim() != m.encoder->dim()) {
      return Status{ErrorCode::kInvalidArgument,
                    "the text encoder (" + options.text_encoder_card + ") gives " +
                        std::to_string((*text)->dim()) + " features, the image encoder " +
                        std::to_string(m.encoder->dim()) + ": they are not one embedding space"};
    }
    m.query_embedding.resize(static_cast<std::size_t>((*text)->dim()));
    if (Status s = (*text)->encode(options.query, m.query_embedding); !s) return s;
  }
  return m;
}

}  // namespace

Expected<RgbdMappingSummary> runRgbdMappingJob(const RgbdMappingJobOptions& options) {
  auto format = io::parseRgbdFormat(options.format);
  if (!format) return format.status();
  auto models = loadJobModels(options);
  if (!models) return models.status();
  PatchEncoder& encoder = *models->encoder;
  const int feature_dim = encoder.dim();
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
  mc.map.feature_dim = feature_dim;
  mc.integration = options.integration;
  mc.integration.floor_z_m = 0.0;  // the alignment puts the floor at z = 0 in M
  mc.footprint_bonus = 0.0f;       // a recording: the first frame is not the robot's footprint
  auto mapper = Mapper::create(mc);
  if (!mapper) return mapper.status();
  const BeliefMap& map = mapper->map();
  PatchGrid patches;
  RgbdMappingSummary summary;
  summary.frames_total = static_cast<int>(frames.size());
  double total_ms = 0.0;
  double encode_ms = 0.0;
  for (const auto& f : frames) {
    const auto e0 = std::chrono::steady_clock::now();
    const Status encoded = encoder.encode({f.rgbView(), {}}, patches);
    const double frame_encode_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - e0).count();
    if (!encoded) {
      ++summary.frames_rejected;
      spdlog::warn("map-rgbd: frame {} rejected by the encoder: {}", f.index, encoded.toString());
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
    encode_ms += frame_encode_ms;
  }
  if (summary.frames_accepted > 0) {
    summary.mean_integration_ms = total_ms / summary.frames_accepted;
    summary.mean_encode_ms = encode_ms / summary.frames_accepted;
  }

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
    if (Status s = writeCroppedPicture(out / "map.png", picture.data(), layers.observed.data(),
                                       g.size_x, g.size_y, box);
        !s) {
      return s;
    }
  }
  if (!options.query.empty()) {
    // S = dot(F, q) per cell (0 where unobserved), the picture over observed cells, same crop.
    SimilarityEngine engine(mc.map);
    if (Status s = engine.setQueries(models->query_embedding, 1); !s) return s;
    engine.update(map);
    const std::vector<float>& sim = engine.similarity(0);
    bool any = false;
    for (std::size_t i = 0; i < sim.size(); ++i) {
      if (!layers.observed[i]) continue;
      summary.max_similarity = any ? std::max(summary.max_similarity, sim[i]) : sim[i];
      any = true;
    }
    if (Status s = io::writeFloatGridTiff(out / "similarity.tiff", sim.data(), g.size_x, g.size_y);
        !s) {
      return s;
    }
    if (!box.empty()) {
      if (Status s = writeCroppedPicture(out / "similarity.png", sim.data(), layers.observed.data(),
                                         g.size_x, g.size_y, box);
          !s) {
        return s;
      }
    }
  }
  nlohmann::json j;
  j["dataset"] = {{"format", options.format}, {"dir", options.dir.string()}};
  j["cell_size_m"] = g.cell_size_m;
  j["grid_size"] = {g.size_x, g.size_y};
  j["feature_dim"] = feature_dim;
  j["patch_encoder"] = models->encoder_name;
  j["patch_grid"] = {encoder.gridRows(), encoder.gridCols()};
  j["mean_encode_ms"] = summary.mean_encode_ms;
  if (!options.query.empty()) {
    j["query"] = {{"text", options.query},
                  {"text_encoder", "model card " + options.text_encoder_card},
                  {"max_similarity", summary.max_similarity}};
  }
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
