#pragma once
// The fuzz input as a YAML document, as the product's loaders read one (host/loadYamlFile): a
// document YAML cannot parse is the loader's kParse, so the target stops there (nullopt).
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz_support.hpp"

namespace divnav::fuzz {

inline std::optional<YAML::Node> asYaml(const std::uint8_t* data, std::size_t size) {
  try {
    return YAML::Load(std::string(asText(data, size)));
  } catch (const YAML::Exception&) {
    return std::nullopt;  // loadYamlFile: kParse
  }
}

}  // namespace divnav::fuzz
