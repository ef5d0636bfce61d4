// Decomposition JSON (language/decomposition_json.hpp: what `divnav decompose` and the eval
// reports read back). A decomposition that loads must save and load again.
#include <cstdio>
#include <cstdlib>

#include "divnav/language/decomposition_json.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  auto d = divnav::decompositionFromJsonString(divnav::fuzz::asText(data, size));
  if (!d) return 0;
  const std::string saved = divnav::decompositionToJsonString(*d);
  auto again = divnav::decompositionFromJsonString(saved);
  if (!again) {
    std::fprintf(stderr, "a loaded decomposition does not load after saving: %s\n",
                 again.status().toString().c_str());
    std::abort();
  }
  return 0;
}
