// Lexicon YAML (language/lexicon.hpp: the lexicon_path / language_dir a decompose stage loads).
// A lexicon that loads must drive the rule-based decomposer on a few instructions.
#include "divnav/language/lexicon.hpp"
#include "divnav/language/rule_decomposer.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  auto lexicon = divnav::Lexicon::fromYamlString(divnav::fuzz::asText(data, size), "fuzz");
  if (!lexicon) return 0;
  const divnav::RuleDecomposer rules(std::move(*lexicon));
  for (const char* instruction : {"find the red cup on the table in the kitchen", "I am thirsty",
                                  "go to a chair that is not near the sofa"}) {
    (void)rules.decomposeConst(instruction);
  }
  return 0;
}
