#pragma once
/// @file model_loader.hpp
/// The model files a robot owner exports, loaded behind the perception interfaces (issue 18;
/// docs/perception.md). Each model file has a YAML model card beside it (model_card.hpp) that
/// names the backend (torchscript | opencv), the file, the preprocessing and the outputs.
///
/// The TorchScript backend is an optional build component (libtorch-dev, CMake option
/// DIVNAV_WITH_TORCH); without it a card that asks for it is refused with kUnavailable saying
/// the component is not built. The OpenCV DNN backend (raw-head YOLO exports) is always built.

#include <memory>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/perception/detector.hpp"
#include "divnav/perception/patch_encoder.hpp"
#include "divnav/perception/text_encoder.hpp"

namespace divnav::models {

/// Whether this build has the TorchScript backend.
bool torchscriptBuilt() noexcept;

/// The image encoder the card at `card_path` describes (a patch grid of unit embeddings).
Expected<std::unique_ptr<PatchEncoder>> loadPatchEncoder(const std::string& card_path);
/// The text encoder the card describes (unit embeddings in the image encoder's space).
Expected<std::unique_ptr<TextEncoder>> loadTextEncoder(const std::string& card_path);
/// The detector the card describes.
Expected<std::unique_ptr<Detector>> loadDetector(const std::string& card_path);

/// A stage's `backend:` against the card at `card_path`: "model" takes whatever backend the
/// card names; "torchscript" or "opencv" must be the card's own (kInvalidArgument saying both
/// otherwise); any other value is kInvalidArgument. The card's own errors as loadModelCard's.
Status checkCardBackend(const std::string& card_path, const std::string& backend);

}  // namespace divnav::models
