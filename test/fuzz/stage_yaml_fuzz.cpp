// Stage / process YAML (`divnav process CONFIG`, `divnav stage TYPE CONFIG`): the process config
// checked by ProcessHost::create, every stage config by its factory in the builtin registry
// (graph/stage_registry.hpp ConfigFields, parseMapConfig, the simulated and language stages).
// Nothing is started. Inputs that name a file, a folder or a server (keys with "path", "dir",
// "url"; the value "lvlm", a backend) are skipped: those values are opened or connected to, not
// parsed, and a fuzzer must not write checkpoints or open sockets.
#include <yaml-cpp/yaml.h>

#include <string>

#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "fuzz_yaml.hpp"

namespace {

const divnav::graph::StageRegistry& registry() {
  static const divnav::graph::StageRegistry r = [] {
    divnav::graph::StageRegistry reg;
    if (!divnav::graph::registerBuiltinStages(reg)) std::abort();
    return reg;
  }();
  return r;
}

/// False if a key names a file, folder or server, a value selects the lvlm backend, or the tree
/// is larger than `budget` nodes (aliases can make a small text a huge tree).
bool harmless(const YAML::Node& n, int& budget) {
  if (--budget < 0) return false;
  if (n.IsScalar()) return n.Scalar() != "lvlm";
  if (n.IsSequence()) {
    for (const YAML::Node& c : n) {
      if (!harmless(c, budget)) return false;
    }
  } else if (n.IsMap()) {
    for (const auto& kv : n) {
      if (kv.first.IsScalar()) {
        const std::string& key = kv.first.Scalar();
        for (const char* side_effect : {"path", "dir", "url"}) {
          if (key.find(side_effect) != std::string::npos) return false;
        }
      }
      if (!harmless(kv.first, budget) || !harmless(kv.second, budget)) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  const auto node = divnav::fuzz::asYaml(data, size);
  if (!node) return 0;
  int budget = 4096;
  if (!harmless(*node, budget)) return 0;
  (void)divnav::host::ProcessHost::create(*node, registry());
  return 0;
}
