// Layout YAML (host/launcher.hpp: what `divnav launch LAYOUT` reads), parsed and checked without
// starting processes (parseLayout); then each process's config as a `divnav process` would check
// it is left to stage_yaml_fuzz.
#include <yaml-cpp/yaml.h>

#include "divnav/host/launcher.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  YAML::Node node;
  try {
    node = YAML::Load(std::string(divnav::fuzz::asText(data, size)));
  } catch (const YAML::Exception&) {
    return 0;  // loadYamlFile: kParse
  }
  (void)divnav::host::parseLayout(node);
  return 0;
}
