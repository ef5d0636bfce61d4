#pragma once
/// @file prompt_template.hpp
/// Prompt text with {{name}} placeholders, read from a file in deploy/language/.

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "divnav/core/status.hpp"

namespace divnav {

/// Immutable after loading: render() is thread safe.
class PromptTemplate {
 public:
  /// Errors: kIo (cannot read), kParse (unbalanced "{{" or a bad placeholder name).
  static Expected<PromptTemplate> loadFile(const std::string& path);
  static Expected<PromptTemplate> fromString(std::string text,
                                             std::string_view origin = "<string>");

  /// Replaces every {{name}} in one pass (values are never re-scanned, so a value that contains
  /// "{{x}}" stays literal). Error kInvalidArgument if a placeholder has no value.
  Expected<std::string> render(const std::map<std::string, std::string>& values) const;

  /// Placeholder names in order of appearance (with repeats).
  const std::vector<std::string>& placeholders() const noexcept { return names_; }

 private:
  std::vector<std::string> pieces_;  ///< Literal text; pieces_[i] comes before names_[i].
  std::vector<std::string> names_;
  std::string origin_;
};

/// The prompts and reply schema of one kind of request, e.g. stem "decompose" loads
/// decompose.system.txt, decompose.user.txt and decompose.schema.json from `dir`.
struct PromptSet {
  PromptTemplate system;
  PromptTemplate user;
  nlohmann::json schema;    ///< The JSON schema of the reply (response_format json_schema).
  std::string schema_name;  ///< The stem.

  /// Errors: kIo, kParse (bad template, schema not valid JSON or not an object).
  static Expected<PromptSet> load(const std::string& dir, const std::string& stem);
};

/// The folder with the language data files: `explicit_dir` if not empty, else $DIVNAV_LANGUAGE_DIR,
/// else the source tree's deploy/language (compiled in), else ./deploy/language. Error kIo if the
/// chosen folder has no lexicon.yaml. Thread safe.
Expected<std::string> findLanguageDataDir(const std::string& explicit_dir = "");

}  // namespace divnav
