#include "divnav/models/torchscript_encoders.hpp"

#include <ATen/Parallel.h>
#include <c10/core/InferenceMode.h>
#include <torch/script.h>

#include <cmath>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "divnav/models/clip_tokenizer.hpp"

namespace divnav::models {
namespace {

std::string shapeText(const at::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

/// Runs `fn`, turning libtorch's exceptions into a Status `code` prefixed by `what`.
template <typename Fn>
Status guarded(ErrorCode code, const std::string& what, Fn&& fn) {
  try {
    return fn();
  } catch (const c10::Error& e) {
    return {code, what + ": " + e.what_without_backtrace()};
  } catch (const std::exception& e) {
    return {code, what + ": " + e.what()};
  }
}

/// The module of `card`, in eval mode, with the card's method.
Expected<torch::jit::Module> loadModule(const ModelCard& card) {
  std::optional<torch::jit::Module> module;
  const Status s = guarded(ErrorCode::kParse,
                           card.where() + ": model " + card.model_path +
                               " is not a TorchScript module (torch.jit.save of a scripted or "
                               "traced model; docs/perception.md)",
                           [&] {
                             module = torch::jit::load(card.model_path, torch::kCPU);
                             module->eval();
                             return Status::ok();
                           });
  if (!s) return s;
  if (!module->find_method(card.method)) {
    return Status{ErrorCode::kInvalidArgument,
                  card.where() + ": method: the module has no method '" + card.method +
                      "' (OpenAI CLIP files: encode_image / encode_text; traced models: forward)"};
  }
  if (card.threads > 0) at::set_num_threads(card.threads);
  return *std::move(module);
}

/// Calls `method` of `module` with one tensor; the result must be a tensor, returned as
/// contiguous float.
Expected<at::Tensor> forward(torch::jit::Module& module, const std::string& method,
                             const at::Tensor& input, const std::string& what) {
  at::Tensor out;
  const Status s = guarded(ErrorCode::kInternal, what, [&] {
    c10::InferenceMode guard;
    c10::IValue result = module.get_method(method)({input});
    if (!result.isTensor()) {
      return Status{ErrorCode::kSizeMismatch,
                    what + ": the model returned a " + result.tagKind() +
                        ", not a tensor (export the method that returns the embeddings)"};
    }
    out = result.toTensor();
    if (out.scalar_type() != at::kFloat) out = out.to(at::kFloat);
    out = out.contiguous();
    return Status::ok();
  });
  if (!s) return s;
  return out;
}

/// A forward pass that throws at load is most likely a card that does not fit the model (input
/// size, vocabulary): kInvalidArgument; other errors keep their code.
Status loadError(const Status& s) {
  if (s.code() == ErrorCode::kInternal) return {ErrorCode::kInvalidArgument, s.message()};
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Image encoder

struct TorchscriptImageEncoder::Impl {
  ModelCard card;
  ImagePreprocessing pre;
  ImageEncoderSection layout;
  torch::jit::Module module;
  std::vector<float> chw;  ///< Preprocessed input; `input` views it (never reallocated).
  at::Tensor input;
  std::vector<double> norms;  ///< Per patch, reused.
  std::string frame_error;    ///< Prefix of a per-frame forward error (made once).

  std::size_t patchCount() const {
    return static_cast<std::size_t>(layout.grid_rows) * static_cast<std::size_t>(layout.grid_cols);
  }

  std::string expectedShape() const {
    const std::string rc =
        std::to_string(layout.grid_rows) + " x " + std::to_string(layout.grid_cols);
    if (layout.layout == ImageEncoderSection::Layout::kFeatureMap) {
      return "1 x " + std::to_string(layout.dim) + " x " + rc +
             " (feature_map: 1 x dim x rows x cols)";
    }
    return "1 x " + std::to_string(layout.skip_tokens + layout.grid_rows * layout.grid_cols) +
           " x " + std::to_string(layout.dim) + " (tokens: 1 x (skip_tokens + rows * cols) x dim)";
  }

  Status checkShape(const at::Tensor& t) const {
    bool ok = false;
    if (layout.layout == ImageEncoderSection::Layout::kFeatureMap) {
      ok = t.dim() == 4 && t.size(0) == 1 && t.size(1) == layout.dim &&
           t.size(2) == layout.grid_rows && t.size(3) == layout.grid_cols;
    } else {
      ok = t.dim() == 3 && t.size(0) == 1 &&
           t.size(1) == layout.skip_tokens + static_cast<int64_t>(patchCount()) &&
           t.size(2) == layout.dim;
    }
    if (ok) return Status::ok();
    return {ErrorCode::kSizeMismatch, card.where() + ": the model's output is " + shapeText(t) +
                                          " but the card's image_encoder section says " +
                                          expectedShape()};
  }

  /// Feature k of patch p in the (checked, contiguous) output.
  float at(const float* data, std::size_t p, int k) const {
    if (layout.layout == ImageEncoderSection::Layout::kFeatureMap) {
      return data[static_cast<std::size_t>(k) * patchCount() + p];  // [dim][rows][cols]
    }
    return data[(static_cast<std::size_t>(layout.skip_tokens) + p) * layout.dim + k];
  }
};

TorchscriptImageEncoder::TorchscriptImageEncoder(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}
TorchscriptImageEncoder::~TorchscriptImageEncoder() = default;

Expected<std::unique_ptr<TorchscriptImageEncoder>> TorchscriptImageEncoder::load(
    const ModelCard& card) {
  if (card.kind != ModelKind::kImageEncoder || !card.image_encoder || !card.preprocessing) {
    return Status{ErrorCode::kInvalidArgument,
                  card.where() + ": kind is " + toString(card.kind) + ", not image_encoder"};
  }
  if (card.preprocessing->resize != ResizeMode::kStretch) {
    return Status{ErrorCode::kInvalidArgument,
                  card.where() + ": preprocess.resize: " + toString(card.preprocessing->resize) +
                      " is refused for an image encoder: its patch grid must cover the whole "
                      "image (a centre crop leaves the borders unseen, a letterbox makes patches "
                      "of padding); use stretch"};
  }
  auto module = loadModule(card);
  if (!module) return module.status();
  auto impl = std::make_unique<Impl>();
  impl->card = card;
  impl->pre = *card.preprocessing;
  impl->layout = *card.image_encoder;
  impl->module = *std::move(module);
  impl->frame_error = card.where() + ": forward pass failed";
  const int w = impl->pre.input_width_px;
  const int h = impl->pre.input_height_px;
  impl->chw.assign(static_cast<std::size_t>(3) * w * h, 0.0f);
  impl->norms.assign(impl->patchCount(), 0.0);
  impl->input = torch::from_blob(impl->chw.data(), {1, 3, h, w}, torch::kFloat);
  // Two warm-up passes (the profiling executor optimises after the first) on a zero input;
  // the second's shape is checked.
  const std::string what = card.where() + ": the forward pass of " + card.method +
                           " on a 1 x 3 x " + std::to_string(h) + " x " + std::to_string(w) +
                           " input (preprocess.input_height_px x input_width_px) failed";
  for (int pass = 0; pass < 2; ++pass) {
    auto out = forward(impl->module, card.method, impl->input, what);
    if (!out) return loadError(out.status());
    if (Status s = impl->checkShape(*out); !s) return s;
  }
  return std::unique_ptr<TorchscriptImageEncoder>(new TorchscriptImageEncoder(std::move(impl)));
}

int TorchscriptImageEncoder::dim() const noexcept { return impl_->layout.dim; }
int TorchscriptImageEncoder::gridRows() const noexcept { return impl_->layout.grid_rows; }
int TorchscriptImageEncoder::gridCols() const noexcept { return impl_->layout.grid_cols; }

Status TorchscriptImageEncoder::encode(const EncoderInput& input, PatchGrid& out) {
  Impl& m = *impl_;
  if (Status s = preprocessImage(input.rgb, m.pre, m.chw); !s) {
    return {s.code(), m.card.name + ": " + s.message()};
  }
  auto result = forward(m.module, m.card.method, m.input, m.frame_error);
  if (!result) return result.status();
  if (Status s = m.checkShape(*result); !s) return s;
  const float* data = result->data_ptr<float>();
  const std::size_t patches = m.patchCount();
  const int dim = m.layout.dim;
  // First pass: every value finite, every patch of non-zero norm; only then write `out`.
  for (std::size_t p = 0; p < patches; ++p) {
    double n2 = 0.0;
    for (int k = 0; k < dim; ++k) {
      const double v = m.at(data, p, k);
      n2 += v * v;
    }
    if (!std::isfinite(n2) || n2 <= 0.0) {
      const int r = static_cast<int>(p) / m.layout.grid_cols;
      const int c = static_cast<int>(p) % m.layout.grid_cols;
      return {ErrorCode::kNonFinite, m.card.name + ": patch (" + std::to_string(r) + ", " +
                                         std::to_string(c) + ") of the model's output is " +
                                         (n2 <= 0.0 ? "all zero" : "not finite") +
                                         "; the frame is rejected"};
    }
    m.norms[p] = std::sqrt(n2);
  }
  out.grid_rows = m.layout.grid_rows;
  out.grid_cols = m.layout.grid_cols;
  out.dim = dim;
  out.data.resize(patches * static_cast<std::size_t>(dim));
  for (std::size_t p = 0; p < patches; ++p) {
    const double inv = 1.0 / m.norms[p];
    float* e = out.data.data() + p * static_cast<std::size_t>(dim);
    for (int k = 0; k < dim; ++k) e[k] = static_cast<float>(m.at(data, p, k) * inv);
  }
  return Status::ok();
}

// ---------------------------------------------------------------------------------------------
// Text encoder

struct TorchscriptTextEncoder::Impl {
  ModelCard card;
  TextEncoderSection text;
  std::optional<ClipTokenizer> tokenizer;
  torch::jit::Module module;
  std::vector<std::int64_t> tokens;  ///< 1 x context_length; `input` views it.
  at::Tensor input;
  std::string frame_error;  ///< Prefix of a per-call forward error (made once).
  std::string prompted;     ///< The card's prompt with the query in it (capacity kept).

  Status checkShape(const at::Tensor& t) const {
    if (t.dim() == 2 && t.size(0) == 1 && t.size(1) == text.dim) return Status::ok();
    return {ErrorCode::kSizeMismatch, card.where() + ": the model's output is " + shapeText(t) +
                                          " but the card's text_encoder.dim says 1 x " +
                                          std::to_string(text.dim)};
  }
};

TorchscriptTextEncoder::TorchscriptTextEncoder(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}
TorchscriptTextEncoder::~TorchscriptTextEncoder() = default;

Expected<std::unique_ptr<TorchscriptTextEncoder>> TorchscriptTextEncoder::load(
    const ModelCard& card) {
  if (card.kind != ModelKind::kTextEncoder || !card.text_encoder) {
    return Status{ErrorCode::kInvalidArgument,
                  card.where() + ": kind is " + toString(card.kind) + ", not text_encoder"};
  }
  auto tokenizer =
      ClipTokenizer::loadMergesFile(card.text_encoder->merges_path, card.text_encoder->max_merges);
  if (!tokenizer) {
    return Status{tokenizer.status().code(),
                  card.where() + ": text_encoder.merges: " + tokenizer.status().message()};
  }
  auto module = loadModule(card);
  if (!module) return module.status();
  auto impl = std::make_unique<Impl>();
  impl->card = card;
  impl->text = *card.text_encoder;
  impl->tokenizer.emplace(*std::move(tokenizer));
  impl->module = *std::move(module);
  impl->frame_error = card.where() + ": forward pass failed";
  impl->tokens.assign(static_cast<std::size_t>(impl->text.context_length), 0);
  impl->input = torch::from_blob(impl->tokens.data(), {1, impl->text.context_length}, torch::kLong);
  // Warm-up on the empty text (start and end of text: the end-of-text id is the vocabulary's
  // largest, so a token embedding smaller than the vocabulary fails here, not per query).
  if (auto n = impl->tokenizer->tokenize("", impl->tokens); !n) return n.status();
  const std::string what = card.where() + ": the forward pass of " + card.method + " on a 1 x " +
                           std::to_string(impl->text.context_length) +
                           " int64 token tensor (text_encoder.context_length; vocabulary of " +
                           std::to_string(impl->tokenizer->vocabularySize()) + ") failed";
  for (int pass = 0; pass < 2; ++pass) {
    auto out = forward(impl->module, card.method, impl->input, what);
    if (!out) return loadError(out.status());
    if (Status s = impl->checkShape(*out); !s) return s;
  }
  return std::unique_ptr<TorchscriptTextEncoder>(new TorchscriptTextEncoder(std::move(impl)));
}

int TorchscriptTextEncoder::dim() const noexcept { return impl_->text.dim; }

Status TorchscriptTextEncoder::encode(std::string_view text, std::span<float> out) {
  Impl& m = *impl_;
  if (out.size() != static_cast<std::size_t>(m.text.dim)) {
    return {ErrorCode::kSizeMismatch,
            m.card.name + ": the output holds " + std::to_string(out.size()) +
                " floats, the encoder gives " + std::to_string(m.text.dim)};
  }
  const std::size_t at = m.text.prompt.find("{}");
  m.prompted.assign(m.text.prompt, 0, at);
  m.prompted.append(text);
  m.prompted.append(m.text.prompt, at + 2);
  if (auto n = m.tokenizer->tokenize(m.prompted, m.tokens); !n) {
    return {n.status().code(), m.card.name + ": " + n.status().message()};
  }
  auto result = forward(m.module, m.card.method, m.input, m.frame_error);
  if (!result) return result.status();
  if (Status s = m.checkShape(*result); !s) return s;
  const float* data = result->data_ptr<float>();
  double n2 = 0.0;
  for (int k = 0; k < m.text.dim; ++k) n2 += static_cast<double>(data[k]) * data[k];
  if (!std::isfinite(n2) || n2 <= 0.0) {
    return {ErrorCode::kNonFinite, m.card.name + ": the embedding of '" + std::string(text) +
                                       "' is " + (n2 <= 0.0 ? "all zero" : "not finite")};
  }
  const double inv = 1.0 / std::sqrt(n2);
  for (int k = 0; k < m.text.dim; ++k) out[k] = static_cast<float>(data[k] * inv);
  return Status::ok();
}

}  // namespace divnav::models
