// Episode JSON (sim/episode.hpp: episodesFromJson, what `--episodes FILE` and episodes_path load).
// Episodes that load must save and load again.
#include <cstdio>
#include <cstdlib>

#include "divnav/sim/episode.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  auto episodes = divnav::sim::episodesFromJson(divnav::fuzz::asText(data, size));
  if (!episodes) return 0;
  const std::string saved = divnav::sim::episodesToJson(*episodes);
  auto again = divnav::sim::episodesFromJson(saved);
  if (!again) {
    std::fprintf(stderr, "loaded episodes do not load after saving: %s\n",
                 again.status().toString().c_str());
    std::abort();
  }
  return 0;
}
