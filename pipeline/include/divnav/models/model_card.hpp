#pragma once
/// @file model_card.hpp
/// The YAML model card beside an exported model file (docs/perception.md, "Model cards"): which
/// backend runs it, the file, the TorchScript method, the image preprocessing and the outputs.
///
/// The common part and the encoder sections are parsed here; the `detector:` section is kept as a
/// YAML node that the detector loader parses itself (CardSection helps it name the card and the
/// key in its errors). Unknown keys are refused; every error names the card file and the key;
/// relative file names are resolved against the card's folder and must exist.

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "divnav/core/status.hpp"
#include "divnav/models/image_preprocess.hpp"

namespace divnav::models {

enum class ModelKind { kImageEncoder, kTextEncoder, kDetector };
enum class ModelBackend { kTorchscript, kOpencv };

/// "image_encoder", "text_encoder", "detector".
const char* toString(ModelKind kind) noexcept;
/// "torchscript", "opencv".
const char* toString(ModelBackend backend) noexcept;

/// The `image_encoder:` section: how the model's output tensor holds the patch grid.
struct ImageEncoderSection {
  enum class Layout {
    kFeatureMap,  ///< 1 x dim x grid_rows x grid_cols (a CNN's feature map, NCHW).
    kTokens,      ///< 1 x (skip_tokens + grid_rows * grid_cols) x dim (a ViT's tokens).
  };
  Layout layout = Layout::kFeatureMap;
  int skip_tokens = 0;  ///< kTokens: leading tokens that are no patch (1 for CLIP's class token).
  int grid_rows = 0;    ///< Patch rows the output holds (required).
  int grid_cols = 0;    ///< Patch columns (required).
  int dim = 0;          ///< Feature dimension (required).
};

/// The `text_encoder:` section: the tokenizer and the output.
struct TextEncoderSection {
  std::string merges_path;  ///< BPE merges file (bpe_simple_vocab_16e6.txt[.gz]), resolved.
  int context_length = 77;  ///< Tokens per text, start- and end-of-text included.
  int max_merges = 49152 - 256 - 2;  ///< Merges read from the file (CLIP: 48894).
  int dim = 0;                       ///< Feature dimension (required).
  /// The text the model is given for a query: "{}" is replaced by the query. OneMap embeds
  /// "a " + query (method.md); "{}" alone gives the query as it is.
  std::string prompt = "a {}";
};

struct ModelCard {
  std::string card_path;  ///< The card file as given.
  std::string name;       ///< Free text for logs (default: the card file's stem).
  ModelKind kind = ModelKind::kImageEncoder;
  ModelBackend backend = ModelBackend::kTorchscript;
  std::string model_path;          ///< The model file, resolved against the card's folder (exists).
  std::string method = "forward";  ///< TorchScript method to call (e.g. encode_image).
  int threads = 1;  ///< Intra-op threads of the backend (process-wide); 0 = library default.
  /// Image models (image_encoder, detector): required `preprocess:` section.
  std::optional<ImagePreprocessing> preprocessing;
  std::optional<ImageEncoderSection> image_encoder;  ///< kind image_encoder.
  std::optional<TextEncoderSection> text_encoder;    ///< kind text_encoder.
  /// kind detector: the raw `detector:` section (a map, unparsed here; a null node if absent).
  YAML::Node detector;

  /// "model card <card_path>" (error message prefix).
  std::string where() const { return "model card " + card_path; }
};

/// Reads and checks the card at `path`. kIo if it or the model file cannot be read, kParse for
/// bad YAML, an unknown key, a missing required key or a value of the wrong type,
/// kInvalidArgument for a value outside its domain. Messages name the card file and the key
/// ("model card /m/clip.yaml: preprocess.std: must be > 0").
Expected<ModelCard> loadModelCard(const std::string& path);

/// Typed reads of one map of a card with errors naming the card and the key. Used for the
/// card's own sections and by the detector loader for `detector:`.
class CardSection {
 public:
  /// `node` may be null (an absent section: every key absent). `prefix` is the section's key
  /// path ("detector"), empty for the top level.
  CardSection(std::string card_path, YAML::Node node, std::string prefix);

  /// kParse naming the first key that is not in `allowed` (or if the section is not a map).
  Status checkKeys(std::initializer_list<std::string_view> allowed) const;
  bool has(std::string_view key) const;

  /// Absent: `fallback`, or kParse "required" without one. Wrong type: kParse.
  Expected<int> getInt(std::string_view key, std::optional<int> fallback = std::nullopt) const;
  Expected<float> getFloat(std::string_view key,
                           std::optional<float> fallback = std::nullopt) const;
  Expected<bool> getBool(std::string_view key, std::optional<bool> fallback = std::nullopt) const;
  Expected<std::string> getString(std::string_view key,
                                  std::optional<std::string> fallback = std::nullopt) const;
  /// A list of exactly `count` numbers.
  Expected<std::vector<float>> getFloats(
      std::string_view key, std::size_t count,
      std::optional<std::vector<float>> fallback = std::nullopt) const;
  /// A file name resolved against the card's folder; kIo naming the key if it does not exist.
  Expected<std::string> getPath(std::string_view key) const;
  /// The nested map `key` as a section (null node if absent; kParse if present but not a map).
  Expected<CardSection> child(std::string_view key) const;

  /// A Status `code` "model card <path>: <prefix.key>: <what>".
  Status error(std::string_view key, std::string_view what,
               ErrorCode code = ErrorCode::kParse) const;
  const YAML::Node& node() const noexcept { return node_; }
  const std::string& cardPath() const noexcept { return card_path_; }

 private:
  std::string keyPath(std::string_view key) const;
  YAML::Node node_;
  std::string card_path_;
  std::string prefix_;
};

/// `file` resolved against the folder of `card_path` (unchanged if absolute).
std::string resolveBesideCard(const std::string& card_path, const std::string& file);

}  // namespace divnav::models
