// Layout YAML (host/launcher.hpp: what `divnav launch LAYOUT` reads), parsed and checked without
// starting processes (parseLayout); then each process's config as a `divnav process` would check
// it is left to stage_yaml_fuzz.
#include "divnav/host/launcher.hpp"
#include "fuzz_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  const auto node = divnav::fuzz::asYaml(data, size);
  if (!node) return 0;
  (void)divnav::host::parseLayout(*node);
  return 0;
}
