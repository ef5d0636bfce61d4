#include "divnav/models/model_card.hpp"

#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

namespace divnav::models {
namespace {

namespace fs = std::filesystem;

/// Runs a yaml-cpp conversion, turning its exceptions into a kParse naming the key.
template <typename T>
Expected<T> convert(const CardSection& section, std::string_view key, const YAML::Node& value,
                    const char* type_name) {
  if (!value.IsScalar()) return section.error(key, std::string("must be ") + type_name);
  try {
    return value.as<T>();
  } catch (const std::exception&) {
    return section.error(key,
                         std::string("must be ") + type_name + ", got '" + value.Scalar() + "'");
  }
}

Expected<ImagePreprocessing> parsePreprocess(const CardSection& s) {
  if (Status st = s.checkKeys({"input_width_px", "input_height_px", "resize", "channel_order",
                               "scale", "mean", "std", "pad_value"});
      !st) {
    return st;
  }
  ImagePreprocessing p;
  auto w = s.getInt("input_width_px");
  if (!w) return w.status();
  auto h = s.getInt("input_height_px");
  if (!h) return h.status();
  p.input_width_px = *w;
  p.input_height_px = *h;
  if (*w <= 0 || *w > ImagePreprocessing::kMaxInputSidePx) {
    return s.error("input_width_px",
                   "must be 1.." + std::to_string(ImagePreprocessing::kMaxInputSidePx),
                   ErrorCode::kInvalidArgument);
  }
  if (*h <= 0 || *h > ImagePreprocessing::kMaxInputSidePx) {
    return s.error("input_height_px",
                   "must be 1.." + std::to_string(ImagePreprocessing::kMaxInputSidePx),
                   ErrorCode::kInvalidArgument);
  }
  auto resize = s.getString("resize", std::string("stretch"));
  if (!resize) return resize.status();
  auto mode = parseResizeMode(*resize);
  if (!mode) return s.error("resize", mode.status().message());
  p.resize = *mode;
  auto order = s.getString("channel_order", std::string("rgb"));
  if (!order) return order.status();
  if (*order != "rgb" && *order != "bgr") return s.error("channel_order", "must be rgb or bgr");
  p.bgr = *order == "bgr";
  auto scale = s.getFloat("scale", 1.0f / 255.0f);
  if (!scale) return scale.status();
  if (!std::isfinite(*scale) || *scale == 0.0f) {
    return s.error("scale", "must be finite and non-zero", ErrorCode::kInvalidArgument);
  }
  p.scale = *scale;
  auto mean = s.getFloats("mean", 3, std::vector<float>{0.0f, 0.0f, 0.0f});
  if (!mean) return mean.status();
  auto std_dev = s.getFloats("std", 3, std::vector<float>{1.0f, 1.0f, 1.0f});
  if (!std_dev) return std_dev.status();
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite((*mean)[k])) {
      return s.error("mean", "must be finite", ErrorCode::kInvalidArgument);
    }
    if (!std::isfinite((*std_dev)[k]) || (*std_dev)[k] <= 0.0f) {
      return s.error("std", "must be finite and > 0", ErrorCode::kInvalidArgument);
    }
    p.mean[k] = (*mean)[k];
    p.std[k] = (*std_dev)[k];
  }
  auto pad = s.getInt("pad_value", 114);
  if (!pad) return pad.status();
  if (*pad < 0 || *pad > 255) {
    return s.error("pad_value", "must be 0..255", ErrorCode::kInvalidArgument);
  }
  p.pad_value = *pad;
  if (Status st = p.validate(); !st) {
    return Status{ErrorCode::kInvalidArgument, s.error("", st.message()).message()};
  }
  return p;
}

Expected<ImageEncoderSection> parseImageEncoder(const CardSection& s) {
  if (Status st = s.checkKeys({"layout", "skip_tokens", "grid_rows", "grid_cols", "dim"}); !st) {
    return st;
  }
  ImageEncoderSection e;
  auto layout = s.getString("layout");
  if (!layout) return layout.status();
  if (*layout == "feature_map") {
    e.layout = ImageEncoderSection::Layout::kFeatureMap;
  } else if (*layout == "tokens") {
    e.layout = ImageEncoderSection::Layout::kTokens;
  } else {
    return s.error("layout",
                   "must be feature_map (1 x dim x rows x cols) or tokens "
                   "(1 x tokens x dim), got '" +
                       *layout + "'");
  }
  auto skip = s.getInt("skip_tokens", 0);
  if (!skip) return skip.status();
  if (*skip < 0) return s.error("skip_tokens", "must be >= 0", ErrorCode::kInvalidArgument);
  if (*skip != 0 && e.layout != ImageEncoderSection::Layout::kTokens) {
    return s.error("skip_tokens", "applies only to layout: tokens", ErrorCode::kInvalidArgument);
  }
  e.skip_tokens = *skip;
  for (auto [key, out] : {std::pair<const char*, int*>{"grid_rows", &e.grid_rows},
                          {"grid_cols", &e.grid_cols},
                          {"dim", &e.dim}}) {
    auto v = s.getInt(key);
    if (!v) return v.status();
    if (*v <= 0 || *v > 65536) return s.error(key, "must be 1..65536", ErrorCode::kInvalidArgument);
    *out = *v;
  }
  return e;
}

Expected<TextEncoderSection> parseTextEncoder(const CardSection& s) {
  if (Status st = s.checkKeys({"merges", "context_length", "max_merges", "dim", "prompt"}); !st) {
    return st;
  }
  TextEncoderSection t;
  auto merges = s.getPath("merges");
  if (!merges) return merges.status();
  t.merges_path = *merges;
  auto ctx = s.getInt("context_length", 77);
  if (!ctx) return ctx.status();
  if (*ctx < 2 || *ctx > 4096) {
    return s.error("context_length", "must be 2..4096 (start and end of text included)",
                   ErrorCode::kInvalidArgument);
  }
  t.context_length = *ctx;
  auto max_merges = s.getInt("max_merges", 49152 - 256 - 2);
  if (!max_merges) return max_merges.status();
  if (*max_merges < 0) return s.error("max_merges", "must be >= 0", ErrorCode::kInvalidArgument);
  t.max_merges = *max_merges;
  auto dim = s.getInt("dim");
  if (!dim) return dim.status();
  if (*dim <= 0 || *dim > 65536) {
    return s.error("dim", "must be 1..65536", ErrorCode::kInvalidArgument);
  }
  t.dim = *dim;
  auto prompt = s.getString("prompt", t.prompt);
  if (!prompt) return prompt.status();
  const std::size_t at = prompt->find("{}");
  if (at == std::string::npos || prompt->find("{}", at + 2) != std::string::npos) {
    return s.error("prompt", "must hold \"{}\" (the query) exactly once, e.g. \"a {}\"",
                   ErrorCode::kInvalidArgument);
  }
  t.prompt = *prompt;
  return t;
}

}  // namespace

const char* toString(ModelKind kind) noexcept {
  switch (kind) {
    case ModelKind::kImageEncoder:
      return "image_encoder";
    case ModelKind::kTextEncoder:
      return "text_encoder";
    case ModelKind::kDetector:
      return "detector";
  }
  return "?";
}

const char* toString(ModelBackend backend) noexcept {
  switch (backend) {
    case ModelBackend::kTorchscript:
      return "torchscript";
    case ModelBackend::kOpencv:
      return "opencv";
  }
  return "?";
}

std::string resolveBesideCard(const std::string& card_path, const std::string& file) {
  const fs::path p(file);
  if (p.is_absolute()) return file;
  return (fs::path(card_path).parent_path() / p).lexically_normal().string();
}

CardSection::CardSection(std::string card_path, YAML::Node node, std::string prefix)
    : node_(std::move(node)), card_path_(std::move(card_path)), prefix_(std::move(prefix)) {}

std::string CardSection::keyPath(std::string_view key) const {
  if (prefix_.empty()) return std::string(key);
  if (key.empty()) return prefix_;
  return prefix_ + "." + std::string(key);
}

Status CardSection::error(std::string_view key, std::string_view what, ErrorCode code) const {
  const std::string k = keyPath(key);
  return {code,
          "model card " + card_path_ + ": " + (k.empty() ? "" : k + ": ") + std::string(what)};
}

Status CardSection::checkKeys(std::initializer_list<std::string_view> allowed) const {
  if (!node_ || node_.IsNull()) return Status::ok();
  if (!node_.IsMap()) return error("", "must be a map of key: value");
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    bool known = false;
    for (std::string_view a : allowed) known = known || a == key;
    if (!known) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return error(key, "unknown key (known here: " + list + ")");
    }
  }
  return Status::ok();
}

bool CardSection::has(std::string_view key) const {
  if (!node_ || !node_.IsMap()) return false;
  const YAML::Node v = node_[std::string(key)];
  return v && !v.IsNull();
}

Expected<int> CardSection::getInt(std::string_view key, std::optional<int> fallback) const {
  if (!has(key)) {
    if (fallback) return *fallback;
    return error(key, "required (an integer)");
  }
  return convert<int>(*this, key, node_[std::string(key)], "an integer");
}

Expected<float> CardSection::getFloat(std::string_view key, std::optional<float> fallback) const {
  if (!has(key)) {
    if (fallback) return *fallback;
    return error(key, "required (a number)");
  }
  return convert<float>(*this, key, node_[std::string(key)], "a number");
}

Expected<bool> CardSection::getBool(std::string_view key, std::optional<bool> fallback) const {
  if (!has(key)) {
    if (fallback) return *fallback;
    return error(key, "required (true or false)");
  }
  return convert<bool>(*this, key, node_[std::string(key)], "true or false");
}

Expected<std::string> CardSection::getString(std::string_view key,
                                             std::optional<std::string> fallback) const {
  if (!has(key)) {
    if (fallback) return *fallback;
    return error(key, "required (a string)");
  }
  const YAML::Node v = node_[std::string(key)];
  if (!v.IsScalar()) return error(key, "must be a string");
  return v.Scalar();
}

Expected<std::vector<float>> CardSection::getFloats(
    std::string_view key, std::size_t count, std::optional<std::vector<float>> fallback) const {
  if (!has(key)) {
    if (fallback) return *fallback;
    return error(key, "required (a list of " + std::to_string(count) + " numbers)");
  }
  const YAML::Node v = node_[std::string(key)];
  const std::string what = "must be a list of " + std::to_string(count) + " numbers";
  if (!v.IsSequence() || v.size() != count) return error(key, what);
  std::vector<float> out;
  out.reserve(count);
  for (const auto& item : v) {
    if (!item.IsScalar()) return error(key, what);
    try {
      out.push_back(item.as<float>());
    } catch (const std::exception&) {
      return error(key, what + ", got '" + item.Scalar() + "'");
    }
  }
  return out;
}

Expected<std::string> CardSection::getPath(std::string_view key) const {
  auto name = getString(key);
  if (!name) return name.status();
  if (name->empty()) return error(key, "must name a file");
  const std::string path = resolveBesideCard(card_path_, *name);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return error(key,
                 "file " + path +
                     " does not exist (relative names are resolved against "
                     "the card's folder)",
                 ErrorCode::kIo);
  }
  return path;
}

Expected<CardSection> CardSection::child(std::string_view key) const {
  YAML::Node v;
  if (has(key)) {
    v = node_[std::string(key)];
    if (!v.IsMap()) return error(key, "must be a map of key: value");
  }
  return CardSection(card_path_, v, keyPath(key));
}

Expected<ModelCard> loadModelCard(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return Status{ErrorCode::kIo, "model card " + path + " does not exist or is not a file"};
  }
  YAML::Node root;
  try {
    std::ifstream in(path);
    if (!in) return Status{ErrorCode::kIo, "model card " + path + " cannot be read"};
    std::stringstream text;
    text << in.rdbuf();
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    return Status{ErrorCode::kParse, "model card " + path + ": not valid YAML: " + e.what()};
  }
  if (!root.IsMap()) {
    return Status{ErrorCode::kParse,
                  "model card " + path + ": must be a YAML map (kind, backend, model, ...)"};
  }
  const CardSection s(path, root, "");
  if (Status st = s.checkKeys({"name", "kind", "backend", "model", "method", "threads",
                               "preprocess", "image_encoder", "text_encoder", "detector"});
      !st) {
    return st;
  }
  ModelCard card;
  card.card_path = path;
  auto name = s.getString("name", fs::path(path).stem().string());
  if (!name) return name.status();
  card.name = *name;

  auto kind = s.getString("kind");
  if (!kind) return kind.status();
  if (*kind == "image_encoder") {
    card.kind = ModelKind::kImageEncoder;
  } else if (*kind == "text_encoder") {
    card.kind = ModelKind::kTextEncoder;
  } else if (*kind == "detector") {
    card.kind = ModelKind::kDetector;
  } else {
    return s.error("kind", "must be image_encoder, text_encoder or detector, got '" + *kind + "'");
  }
  auto backend = s.getString("backend");
  if (!backend) return backend.status();
  if (*backend == "torchscript") {
    card.backend = ModelBackend::kTorchscript;
  } else if (*backend == "opencv") {
    card.backend = ModelBackend::kOpencv;
  } else {
    return s.error("backend", "must be torchscript or opencv, got '" + *backend + "'");
  }
  auto model = s.getPath("model");
  if (!model) return model.status();
  card.model_path = *model;
  auto method = s.getString("method", std::string("forward"));
  if (!method) return method.status();
  if (method->empty()) return s.error("method", "must name a method (e.g. forward)");
  card.method = *method;
  auto threads = s.getInt("threads", 1);
  if (!threads) return threads.status();
  if (*threads < 0 || *threads > 256) {
    return s.error("threads", "must be 0 (library default) .. 256", ErrorCode::kInvalidArgument);
  }
  card.threads = *threads;

  // Sections: the one(s) of the card's kind are required, another kind's are refused.
  const bool image_model = card.kind != ModelKind::kTextEncoder;
  auto refuse = [&](const char* key) {
    return s.error(key, std::string("does not belong in a card of kind ") + toString(card.kind));
  };
  if (image_model) {
    if (!s.has("preprocess")) return s.error("preprocess", "required for an image model");
    auto pre = s.child("preprocess");
    if (!pre) return pre.status();
    auto p = parsePreprocess(*pre);
    if (!p) return p.status();
    card.preprocessing = *p;
  } else if (s.has("preprocess")) {
    return refuse("preprocess");
  }
  if (card.kind == ModelKind::kImageEncoder) {
    if (!s.has("image_encoder")) return s.error("image_encoder", "required for an image encoder");
    auto sec = s.child("image_encoder");
    if (!sec) return sec.status();
    auto e = parseImageEncoder(*sec);
    if (!e) return e.status();
    card.image_encoder = *e;
  } else if (s.has("image_encoder")) {
    return refuse("image_encoder");
  }
  if (card.kind == ModelKind::kTextEncoder) {
    if (!s.has("text_encoder")) return s.error("text_encoder", "required for a text encoder");
    auto sec = s.child("text_encoder");
    if (!sec) return sec.status();
    auto t = parseTextEncoder(*sec);
    if (!t) return t.status();
    card.text_encoder = *t;
  } else if (s.has("text_encoder")) {
    return refuse("text_encoder");
  }
  if (card.kind == ModelKind::kDetector) {
    if (s.has("detector")) {
      auto sec = s.child("detector");
      if (!sec) return sec.status();
      card.detector = sec->node();
    }
  } else if (s.has("detector")) {
    return refuse("detector");
  }
  return card;
}

}  // namespace divnav::models
