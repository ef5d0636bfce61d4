#pragma once
// Helpers shared by the fuzz targets (test/fuzz/*_fuzz.cpp): the input as text, a first-line split
// for targets that take two inputs, and silencing the product's logs (a fuzzer runs millions of
// inputs; a warning per rejected input would dominate the run).
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>

namespace divnav::fuzz {

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// (text before the first '\n', text after it); no '\n': (text, "").
inline std::pair<std::string_view, std::string_view> splitFirstLine(std::string_view text) {
  const std::size_t eol = text.find('\n');
  if (eol == std::string_view::npos) return {text, {}};
  return {text.substr(0, eol), text.substr(eol + 1)};
}

inline void quietLogs() {
  static const bool once = [] {
    spdlog::set_level(spdlog::level::off);
    return true;
  }();
  (void)once;
}

}  // namespace divnav::fuzz
