#pragma once
/// @file torchscript_encoders.hpp
/// Image and text encoders running TorchScript modules with libtorch (CPU, eval mode, no
/// autograd). Built only with the TorchScript component (DIVNAV_WITH_TORCH, libtorch-dev);
/// created through model_loader.hpp. The header has no libtorch types (pimpl).
///
/// Image encoder: the frame is preprocessed as the card says (image_preprocess.hpp), the card's
/// method is called with a 1 x 3 x H x W float tensor, and the output (a 1 x dim x rows x cols
/// feature map, or 1 x tokens x dim ViT tokens with leading tokens skipped) becomes a PatchGrid of
/// unit vectors, patch (r, c) at index r * cols + c. Only `resize: stretch` is accepted: the patch
/// grid must cover the whole image (core/patch_grid.hpp), which a centre crop (borders unseen) or a
/// letterbox (patches of padding) would break.
///
/// Text encoder: the text is tokenized with CLIP's BPE (clip_tokenizer.hpp) into a 1 x
/// context_length int64 tensor, the card's method is called, its 1 x dim output normalised.
///
/// The output shape is checked at load with warm-up forward passes on a dummy input; per call a
/// non-finite or zero-norm output, a bad image or text, or an exception from libtorch gives an
/// error Status (the output is then unchanged). Steady state: the input tensors and buffers are
/// allocated once; libtorch allocates its own intermediates. Not thread safe.

#include <memory>
#include <span>
#include <string_view>

#include "divnav/core/status.hpp"
#include "divnav/models/model_card.hpp"
#include "divnav/perception/patch_encoder.hpp"
#include "divnav/perception/text_encoder.hpp"

namespace divnav::models {

class TorchscriptImageEncoder final : public PatchEncoder {
 public:
  /// Loads `card` (kind image_encoder, backend torchscript). kIo / kParse if the file is no
  /// TorchScript module or lacks the method, kInvalidArgument for a resize mode other than
  /// stretch, kSizeMismatch if the output shape disagrees with the card.
  static Expected<std::unique_ptr<TorchscriptImageEncoder>> load(const ModelCard& card);
  ~TorchscriptImageEncoder() override;

  int dim() const noexcept override;
  int gridRows() const noexcept override;
  int gridCols() const noexcept override;
  Status encode(const EncoderInput& input, PatchGrid& out) override;

 private:
  struct Impl;
  explicit TorchscriptImageEncoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class TorchscriptTextEncoder final : public TextEncoder {
 public:
  /// Loads `card` (kind text_encoder, backend torchscript) and its merges file.
  static Expected<std::unique_ptr<TorchscriptTextEncoder>> load(const ModelCard& card);
  ~TorchscriptTextEncoder() override;

  int dim() const noexcept override;
  Status encode(std::string_view text, std::span<float> out) override;

 private:
  struct Impl;
  explicit TorchscriptTextEncoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace divnav::models
