// Scene JSON (sim/scene.hpp: sceneFromJson, what `--scene FILE` and scene_path load). A scene that
// loads must save and load again (the saved form is the one the tools write).
#include <cstdio>
#include <cstdlib>

#include "divnav/sim/scene.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  auto scene = divnav::sim::sceneFromJson(divnav::fuzz::asText(data, size));
  if (!scene) return 0;
  const std::string saved = divnav::sim::sceneToJson(*scene);
  auto again = divnav::sim::sceneFromJson(saved);
  if (!again) {
    std::fprintf(stderr, "a loaded scene does not load after saving: %s\n",
                 again.status().toString().c_str());
    std::abort();
  }
  return 0;
}
