#include "divnav/models/yolo_classes.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <fstream>

namespace divnav::models {

namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string fold(const std::string& s) {
  std::string t = trim(s);
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return t;
}

}  // namespace

Expected<std::vector<std::string>> readClassNames(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status(ErrorCode::kIo, "cannot read the class names file '" + path + "'");
  std::vector<std::string> names;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::string name = trim(line);
    if (name.empty()) {
      // A final newline is fine; an empty line in between would shift every later class.
      if (in.peek() == std::char_traits<char>::eof()) break;
      return Status(ErrorCode::kParse, "class names file '" + path + "' line " +
                                           std::to_string(number) +
                                           " is empty (one class name per line)");
    }
    names.push_back(std::move(name));
  }
  if (in.bad()) return Status(ErrorCode::kIo, "reading the class names file '" + path + "' failed");
  if (names.empty())
    return Status(ErrorCode::kParse, "class names file '" + path + "' has no names");
  return names;
}

YoloClassMatcher::YoloClassMatcher(std::vector<std::string> names)
    : names_(std::move(names)), mask_(names_.size(), 0), labels_(names_.size()) {
  folded_names_.reserve(names_.size());
  for (const std::string& n : names_) folded_names_.push_back(fold(n));
}

void YoloClassMatcher::update(const std::vector<std::string>& classes) {
  if (has_list_ && classes == asked_) return;
  has_list_ = true;
  asked_ = classes;
  std::fill(mask_.begin(), mask_.end(), std::uint8_t{0});
  for (std::string& l : labels_) l.clear();
  unknown_current_ = 0;
  for (const std::string& text : classes) {
    const std::string folded = fold(text);
    const auto it = std::find(folded_names_.begin(), folded_names_.end(), folded);
    if (it != folded_names_.end() && !folded.empty()) {
      const auto k = static_cast<std::size_t>(it - folded_names_.begin());
      if (mask_[k] == 0) labels_[k] = text;
      mask_[k] = 1;
      continue;
    }
    ++unknown_current_;
    ++unknown_total_;
    if (logged_.size() < 32 && std::find(logged_.begin(), logged_.end(), text) == logged_.end()) {
      logged_.push_back(text);
      spdlog::warn(
          "detector: the model does not know the class '{}' ({} classes in its names "
          "file); it is not detected",
          text.substr(0, 80), names_.size());
    }
  }
}

}  // namespace divnav::models
