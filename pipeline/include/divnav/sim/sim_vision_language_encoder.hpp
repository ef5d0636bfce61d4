#pragma once
/// @file sim_vision_language_encoder.hpp
/// SIMULATION ONLY. Text and patch encoder over the simulated embedding space, behind the same
/// interfaces a real CLIP/SED encoder implements.
///
/// Patch encoding reads only the label image (EncoderInput::labels): the image is cut into
/// grid_rows x grid_cols patches (pixel u belongs to column floor(u * cols / W)); a patch's
/// embedding is the pixel-area-weighted mean of the visible instances' looks
/// (EmbeddingSpace::visualEmbedding, precomputed per instance), plus Gaussian noise of norm about
/// `patch_noise`, normalised to unit length.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "divnav/perception/patch_encoder.hpp"
#include "divnav/perception/text_encoder.hpp"
#include "divnav/sim/embedding_space.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::sim {

struct SimEncoderConfig {
  EmbeddingSpaceConfig space;
  int grid_rows = 24;
  int grid_cols = 24;
  double patch_noise = 0.15;  ///< Expected norm of the noise added to a unit patch signal.
  std::uint64_t noise_seed = 3;
  int noise_table_size = 1 << 16;  ///< Pre-drawn N(0,1) values the patch noise is cut from.

  Status validate() const;
};

class SimVisionLanguageEncoder final : public TextEncoder, public PatchEncoder {
 public:
  /// The scene must outlive the encoder.
  static Expected<SimVisionLanguageEncoder> create(const Scene& scene,
                                                   const SimEncoderConfig& config);

  int dim() const noexcept override { return space_.dim(); }
  int gridRows() const noexcept override { return config_.grid_rows; }
  int gridCols() const noexcept override { return config_.grid_cols; }

  /// Text: EmbeddingSpace::embedPhrase. Thread safe (const state only).
  Status encode(std::string_view text, std::span<float> out) override;
  /// Patches from the label image. kInvalidArgument without labels or with an image smaller than
  /// the grid; kOutOfRange for a label id the scene does not have (out unchanged in both cases).
  /// Allocation-free after the first call. NOT thread safe (noise stream, scratch).
  Status encode(const EncoderInput& input, PatchGrid& out) override;

  const EmbeddingSpace& space() const noexcept { return space_; }
  /// The noise-free look of an instance (0 = nothing), dim() floats.
  std::span<const float> instanceLook(std::uint32_t id) const;

 private:
  SimVisionLanguageEncoder(const Scene& scene, const SimEncoderConfig& config,
                           EmbeddingSpace space);

  const Scene* scene_;
  SimEncoderConfig config_;
  EmbeddingSpace space_;
  std::vector<float> looks_;        ///< (instances + 1) x dim.
  std::vector<float> noise_table_;  ///< Scaled by patch_noise / sqrt(dim).
  std::uint64_t frames_encoded_ = 0;
};

}  // namespace divnav::sim
