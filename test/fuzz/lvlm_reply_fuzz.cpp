// LVLM replies (an OpenAI-compatible server's answer: untrusted). Input: the instruction on the
// first line, then the reply. The reply is checked as a decomposition reply
// (parseDecompositionReply, against the sanitised instruction and the rule-based result, as
// LvlmDecomposer does) and as a validation reply (parseValidationReply); and as a whole HTTP body
// (extractChatContent), whose content then goes through both checks.
#include <string>

#include "divnav/language/instruction_sanitizer.hpp"
#include "divnav/language/lvlm_client.hpp"
#include "divnav/language/lvlm_decomposer.hpp"
#include "divnav/language/lvlm_validator.hpp"
#include "fuzz_support.hpp"
#include "language_fixture.hpp"

namespace {

void checkReply(std::string_view reply, const std::string* sanitised,
                const divnav::Decomposition* rules_result) {
  const divnav::RuleDecomposer& rules = divnav::fuzz::deployedRules();
  if (sanitised != nullptr) {
    (void)divnav::parseDecompositionReply(reply, *sanitised, rules, rules_result,
                                          divnav::ReplyLimits{}, "fuzz");
  }
  (void)divnav::parseValidationReply(reply, 300);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  const auto [instruction, reply] = divnav::fuzz::splitFirstLine(divnav::fuzz::asText(data, size));
  auto sanitised = divnav::sanitizeInstruction(instruction);
  std::optional<divnav::Decomposition> rules_result;
  if (sanitised) {
    auto r = divnav::fuzz::deployedRules().decomposeConst(*sanitised);
    if (r) rules_result = std::move(*r);
  }
  const std::string* s = sanitised ? &sanitised.value() : nullptr;
  const divnav::Decomposition* rr = rules_result ? &*rules_result : nullptr;
  checkReply(reply, s, rr);
  auto content = divnav::extractChatContent(std::string(reply));
  if (content) checkReply(*content, s, rr);
  return 0;
}
