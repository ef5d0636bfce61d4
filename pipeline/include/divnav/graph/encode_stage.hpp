#pragma once
/// @file encode_stage.hpp
/// Patch encoding (dataflow.md): the newest observation -> its grid of unit patch embeddings
/// (PatchEmbeddingsMsg on `patch_embeddings`), through any PatchEncoder (the simulated
/// vision-language encoder in simulation, a CLIP/SED backbone on a robot). The header is the
/// observation's (same source_seq and stamp), so IntegrateStage pairs the two. Frames that arrive
/// faster than the stage ticks are skipped (latest delivery), never queued.

#include <memory>

#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/perception/patch_encoder.hpp"

namespace divnav::graph {

class EncodeStage final : public dataflow::Stage {
 public:
  /// `keep_alive` holds whatever the encoder refers to (the simulated scene); may be null.
  EncodeStage(std::string name, std::unique_ptr<PatchEncoder> encoder,
              std::shared_ptr<const void> keep_alive = nullptr);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  const PatchEncoder& encoder() const noexcept { return *encoder_; }
  std::uint64_t framesEncoded() const noexcept { return frames_; }

 private:
  std::shared_ptr<const void> keep_alive_;
  std::unique_ptr<PatchEncoder> encoder_;
  dataflow::Subscription<dataflow::ObservationMsg> observations_;
  dataflow::Publisher<dataflow::PatchEmbeddingsMsg> out_;
  PatchGrid grid_;
  std::uint64_t frames_ = 0;
};

/// The encode stage of a backend that reads the camera's colour image (not the simulator's
/// scene), from the rest of its config (`f` has read name and backend):
///   backend: torchscript | model
///                     the image encoder a model card describes (model_card: its path;
///                     models/model_loader.hpp, docs/perception.md; torchscript: the card must
///                     say so, model: whichever backend it names); kUnavailable when the card
///                     needs a component this build lacks (TorchScript)
///   backend: colour   the STAND-IN ColourPatchEncoder (colour statistics, not a vision-language
///                     model; text queries mean nothing to it); keys grid_rows, grid_cols, dim,
///                     seed (defaults 24, 24, 768, 7)
/// kInvalidArgument naming the key for a bad value or an unknown backend.
Expected<std::unique_ptr<EncodeStage>> makeImageEncodeStage(ConfigFields& f, std::string name,
                                                            const std::string& backend);

}  // namespace divnav::graph
