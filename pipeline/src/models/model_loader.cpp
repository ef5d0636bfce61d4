// torchscriptBuilt, loadPatchEncoder, loadTextEncoder (loadDetector: detector_loader.cpp).
#include "divnav/models/model_loader.hpp"

#include "divnav/models/model_card.hpp"

#if DIVNAV_HAVE_TORCH
#include "divnav/models/torchscript_encoders.hpp"
#endif

namespace divnav::models {
namespace {

/// kInvalidArgument if `card` is not of `kind`.
Status expectKind(const ModelCard& card, ModelKind kind) {
  if (card.kind == kind) return Status::ok();
  return {ErrorCode::kInvalidArgument, card.where() + ": kind: is " + toString(card.kind) +
                                           ", but a card of kind " + toString(kind) +
                                           " is needed here"};
}

#if !DIVNAV_HAVE_TORCH
Status torchscriptNotBuilt(const ModelCard& card) {
  return {ErrorCode::kUnavailable,
          card.where() +
              ": backend torchscript: the TorchScript component is not built into "
              "this divnav (install libtorch-dev and configure with "
              "-DDIVNAV_WITH_TORCH=ON or AUTO, then rebuild; docs/perception.md)"};
}
#endif

}  // namespace

bool torchscriptBuilt() noexcept {
#if DIVNAV_HAVE_TORCH
  return true;
#else
  return false;
#endif
}

Expected<std::unique_ptr<PatchEncoder>> loadPatchEncoder(const std::string& card_path) {
  auto card = loadModelCard(card_path);
  if (!card) return card.status();
  if (Status s = expectKind(*card, ModelKind::kImageEncoder); !s) return s;
  if (card->backend != ModelBackend::kTorchscript) {
    return Status{ErrorCode::kInvalidArgument,
                  card->where() +
                      ": backend: image encoders run on torchscript only (OpenCV 4.6 "
                      "DNN miscomputes transformer attention; docs/perception.md)"};
  }
#if DIVNAV_HAVE_TORCH
  auto enc = TorchscriptImageEncoder::load(*card);
  if (!enc) return enc.status();
  return std::unique_ptr<PatchEncoder>(std::move(*enc));
#else
  return torchscriptNotBuilt(*card);
#endif
}

Expected<std::unique_ptr<TextEncoder>> loadTextEncoder(const std::string& card_path) {
  auto card = loadModelCard(card_path);
  if (!card) return card.status();
  if (Status s = expectKind(*card, ModelKind::kTextEncoder); !s) return s;
  if (card->backend != ModelBackend::kTorchscript) {
    return Status{ErrorCode::kInvalidArgument,
                  card->where() +
                      ": backend: text encoders run on torchscript only "
                      "(docs/perception.md)"};
  }
#if DIVNAV_HAVE_TORCH
  auto enc = TorchscriptTextEncoder::load(*card);
  if (!enc) return enc.status();
  return std::unique_ptr<TextEncoder>(std::move(*enc));
#else
  return torchscriptNotBuilt(*card);
#endif
}

Status checkCardBackend(const std::string& card_path, const std::string& backend) {
  if (backend != "model" && backend != "torchscript" && backend != "opencv") {
    return {ErrorCode::kInvalidArgument,
            "backend '" + backend + "' is not model, torchscript or opencv"};
  }
  auto card = loadModelCard(card_path);
  if (!card) return card.status();
  if (backend != "model" && backend != toString(card->backend)) {
    return {ErrorCode::kInvalidArgument, "backend " + backend + ", but model card " + card_path +
                                             " is for " + toString(card->backend)};
  }
  return Status::ok();
}

}  // namespace divnav::models
