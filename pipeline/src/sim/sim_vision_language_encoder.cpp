// SIMULATION ONLY: simulated text and patch encoder.
#include "divnav/sim/sim_vision_language_encoder.hpp"

#include <array>
#include <cmath>

#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {

Status SimEncoderConfig::validate() const {
  if (Status s = space.validate(); !s) return s;
  if (grid_rows < 1 || grid_cols < 1 || grid_rows > 512 || grid_cols > 512) {
    return {ErrorCode::kInvalidArgument, "patch grid must be 1..512 per side"};
  }
  if (!std::isfinite(patch_noise) || patch_noise < 0.0 || patch_noise > 10.0) {
    return {ErrorCode::kInvalidArgument, "patch_noise must be in [0, 10]"};
  }
  if (noise_table_size < 2 * space.dim) {
    return {ErrorCode::kInvalidArgument, "noise_table_size must be at least 2 * dim"};
  }
  return Status::ok();
}

Expected<SimVisionLanguageEncoder> SimVisionLanguageEncoder::create(
    const Scene& scene, const SimEncoderConfig& config) {
  if (Status s = config.validate(); !s) return s;
  auto space = EmbeddingSpace::create(config.space);
  if (!space) return space.status();
  return SimVisionLanguageEncoder(scene, config, std::move(*space));
}

SimVisionLanguageEncoder::SimVisionLanguageEncoder(const Scene& scene,
                                                   const SimEncoderConfig& config,
                                                   EmbeddingSpace space)
    : scene_(&scene), config_(config), space_(std::move(space)) {
  const auto d = static_cast<std::size_t>(space_.dim());
  looks_.assign((scene.instances.size() + 1) * d, 0.0f);
  space_.voidEmbedding(std::span<float>(looks_.data(), d));
  for (const auto& inst : scene.instances) {
    space_.visualEmbedding(scene, inst, std::span<float>(looks_.data() + inst.id * d, d));
  }
  noise_table_.resize(static_cast<std::size_t>(config.noise_table_size));
  SimRandom rng(deriveSeed(config.noise_seed, "patch-noise-table"));
  const double scale = config.patch_noise / std::sqrt(static_cast<double>(d));
  for (float& x : noise_table_) x = static_cast<float>(scale * rng.gaussian());
}

std::span<const float> SimVisionLanguageEncoder::instanceLook(std::uint32_t id) const {
  const auto d = static_cast<std::size_t>(space_.dim());
  if (id > scene_->instances.size()) return {};
  return {looks_.data() + id * d, d};
}

Status SimVisionLanguageEncoder::encode(std::string_view text, std::span<float> out) {
  return space_.embedPhrase(text, out);
}

Status SimVisionLanguageEncoder::encode(const EncoderInput& input, PatchGrid& out) {
  const LabelImageView& labels = input.labels;
  const int rows = config_.grid_rows, cols = config_.grid_cols;
  if (labels.instance_id == nullptr) {
    return {ErrorCode::kInvalidArgument,
            "the simulated patch encoder needs the label image (simulation only)"};
  }
  if (labels.width_px < cols || labels.height_px < rows) {
    return {ErrorCode::kInvalidArgument, "label image " + std::to_string(labels.width_px) + "x" +
                                             std::to_string(labels.height_px) +
                                             " is smaller than the patch grid " +
                                             std::to_string(cols) + "x" + std::to_string(rows)};
  }
  const std::size_t n_px = static_cast<std::size_t>(labels.width_px) * labels.height_px;
  const auto max_id = static_cast<std::uint32_t>(scene_->instances.size());
  for (std::size_t i = 0; i < n_px; ++i) {
    if (labels.instance_id[i] > max_id) {
      return {ErrorCode::kOutOfRange, "label id " + std::to_string(labels.instance_id[i]) +
                                          " is not an instance of the scene (max " +
                                          std::to_string(max_id) + ")"};
    }
  }
  const int d = space_.dim();
  const auto ud = static_cast<std::size_t>(d);
  out.data.resize(static_cast<std::size_t>(rows) * cols * ud);
  out.grid_rows = rows;
  out.grid_cols = cols;
  out.dim = d;
  SimRandom rng(deriveSeed(config_.noise_seed ^ splitMix64(frames_encoded_++), "patch-noise"));
  constexpr int kMaxIds = 32;
  std::array<std::uint32_t, kMaxIds> ids{};
  std::array<int, kMaxIds> counts{};
  const int W = labels.width_px, H = labels.height_px;
  for (int r = 0; r < rows; ++r) {
    const int v0 = r * H / rows, v1 = (r + 1) * H / rows;
    for (int c = 0; c < cols; ++c) {
      const int u0 = c * W / cols, u1 = (c + 1) * W / cols;
      int n_ids = 0, total = 0;
      for (int v = v0; v < v1; ++v) {
        const std::uint32_t* row = labels.instance_id + static_cast<std::size_t>(v) * W;
        for (int u = u0; u < u1; ++u) {
          const std::uint32_t id = row[u];
          int k = 0;
          while (k < n_ids && ids[static_cast<std::size_t>(k)] != id) ++k;
          if (k == n_ids) {
            if (n_ids == kMaxIds) continue;  // a pathological patch: ignore the extra ids
            ids[static_cast<std::size_t>(k)] = id;
            counts[static_cast<std::size_t>(k)] = 0;
            ++n_ids;
          }
          ++counts[static_cast<std::size_t>(k)];
          ++total;
        }
      }
      float* e = out.data.data() + (static_cast<std::size_t>(r) * cols + c) * ud;
      const std::size_t offset = rng.index(noise_table_.size() - ud);
      const float* noise = noise_table_.data() + offset;
      for (int k = 0; k < d; ++k) e[k] = noise[k];
      for (int k = 0; k < n_ids; ++k) {
        const float w =
            static_cast<float>(counts[static_cast<std::size_t>(k)]) / static_cast<float>(total);
        const float* look = looks_.data() + ids[static_cast<std::size_t>(k)] * ud;
        for (int j = 0; j < d; ++j) e[j] += w * look[j];
      }
      double n2 = 0.0;
      for (int j = 0; j < d; ++j) n2 += static_cast<double>(e[j]) * e[j];
      const float inv = n2 > 0.0 ? static_cast<float>(1.0 / std::sqrt(n2)) : 0.0f;
      for (int j = 0; j < d; ++j) e[j] *= inv;
    }
  }
  return Status::ok();
}

}  // namespace divnav::sim
