#include "divnav/language/prompt_template.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace divnav {
namespace {

constexpr std::size_t kMaxFileBytes = 1024 * 1024;

Expected<std::string> readSmallFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(ErrorCode::kIo, "cannot open '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.size() > kMaxFileBytes) {
    return Status(ErrorCode::kParse, "'" + path + "' is larger than 1 MiB");
  }
  return text;
}

bool validName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

}  // namespace

Expected<PromptTemplate> PromptTemplate::loadFile(const std::string& path) {
  auto text = readSmallFile(path);
  if (!text) return text.status();
  return fromString(std::move(*text), path);
}

Expected<PromptTemplate> PromptTemplate::fromString(std::string text, std::string_view origin) {
  PromptTemplate t;
  t.origin_ = std::string(origin);
  std::size_t pos = 0;
  std::string literal;
  while (pos < text.size()) {
    const std::size_t open = text.find("{{", pos);
    const std::size_t stray_close = text.find("}}", pos);
    if (stray_close != std::string::npos && (open == std::string::npos || stray_close < open)) {
      return Status(ErrorCode::kParse, "prompt template " + t.origin_ +
                                           ": '}}' without '{{' at byte " +
                                           std::to_string(stray_close));
    }
    if (open == std::string::npos) {
      literal += text.substr(pos);
      break;
    }
    const std::size_t close = text.find("}}", open + 2);
    if (close == std::string::npos) {
      return Status(ErrorCode::kParse, "prompt template " + t.origin_ + ": '{{' at byte " +
                                           std::to_string(open) + " is never closed");
    }
    const std::string name = text.substr(open + 2, close - open - 2);
    if (!validName(name)) {
      return Status(ErrorCode::kParse, "prompt template " + t.origin_ + ": bad placeholder '{{" +
                                           name + "}}' (use lower_case letters, digits, _)");
    }
    literal += text.substr(pos, open - pos);
    t.pieces_.push_back(std::move(literal));
    literal.clear();
    t.names_.push_back(name);
    pos = close + 2;
  }
  t.pieces_.push_back(std::move(literal));
  return t;
}

Expected<std::string> PromptTemplate::render(
    const std::map<std::string, std::string>& values) const {
  std::string out;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    out += pieces_[i];
    const auto it = values.find(names_[i]);
    if (it == values.end()) {
      return Status(ErrorCode::kInvalidArgument,
                    "prompt template " + origin_ + " needs a value for {{" + names_[i] + "}}");
    }
    out += it->second;
  }
  out += pieces_.back();
  return out;
}

Expected<PromptSet> PromptSet::load(const std::string& dir, const std::string& stem) {
  auto system = PromptTemplate::loadFile(dir + "/" + stem + ".system.txt");
  if (!system) return system.status();
  auto user = PromptTemplate::loadFile(dir + "/" + stem + ".user.txt");
  if (!user) return user.status();
  const std::string schema_path = dir + "/" + stem + ".schema.json";
  auto schema_text = readSmallFile(schema_path);
  if (!schema_text) return schema_text.status();
  nlohmann::json schema = nlohmann::json::parse(*schema_text, nullptr, false);
  if (schema.is_discarded() || !schema.is_object()) {
    return Status(ErrorCode::kParse, "'" + schema_path + "' is not a JSON object");
  }
  return PromptSet{std::move(*system), std::move(*user), std::move(schema), stem};
}

Expected<std::string> findLanguageDataDir(const std::string& explicit_dir) {
  namespace fs = std::filesystem;
  auto hasLexicon = [](const std::string& dir) {
    std::error_code ec;
    return fs::is_regular_file(fs::path(dir) / "lexicon.yaml", ec);
  };
  if (!explicit_dir.empty()) {
    if (hasLexicon(explicit_dir)) return explicit_dir;
    return Status(ErrorCode::kIo,
                  "language data folder '" + explicit_dir + "' has no lexicon.yaml");
  }
  if (const char* env = std::getenv("DIVNAV_LANGUAGE_DIR"); env != nullptr && *env != '\0') {
    if (hasLexicon(env)) return std::string(env);
    return Status(ErrorCode::kIo,
                  std::string("DIVNAV_LANGUAGE_DIR='") + env + "' has no lexicon.yaml");
  }
#ifdef DIVNAV_LANGUAGE_DATA_DIR
  if (hasLexicon(DIVNAV_LANGUAGE_DATA_DIR)) return std::string(DIVNAV_LANGUAGE_DATA_DIR);
#endif
  if (hasLexicon("deploy/language")) return std::string("deploy/language");
  return Status(ErrorCode::kIo,
                "no language data folder found (set DIVNAV_LANGUAGE_DIR to the folder with "
                "lexicon.yaml, e.g. deploy/language)");
}

}  // namespace divnav
