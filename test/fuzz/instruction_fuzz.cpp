// Instructions (untrusted text from the Instruction topic, the command line or an eval file): the
// sanitiser (language/instruction_sanitizer.hpp) and the rule-based decomposer over the deployed
// lexicon, then the result as JSON (what the decompose stage publishes and logs).
#include "divnav/language/decomposition_json.hpp"
#include "divnav/language/instruction_sanitizer.hpp"
#include "fuzz_support.hpp"
#include "language_fixture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  const std::string_view text = divnav::fuzz::asText(data, size);
  (void)divnav::sanitizeInstruction(text);
  const divnav::RuleDecomposer& rules = divnav::fuzz::deployedRules();
  auto d = rules.decomposeConst(text);
  if (d) (void)divnav::decompositionToJsonString(*d);
  (void)rules.looksLikeDemand(text);
  return 0;
}
