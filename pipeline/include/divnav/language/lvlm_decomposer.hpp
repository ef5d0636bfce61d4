#pragma once
/// @file lvlm_decomposer.hpp
/// Decomposition by an LVLM (paper III-C), with the rule-based decomposer as the fallback for
/// every failure: unreachable service, timeout, open breaker, or a reply that fails the checks.

#include <memory>
#include <string>
#include <string_view>

#include "divnav/language/decomposer.hpp"
#include "divnav/language/lvlm_client.hpp"
#include "divnav/language/prompt_template.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav {

struct ReplyLimits {
  std::size_t max_targets = 8;      ///< Longest accepted `targets` array.
  std::size_t max_text_bytes = 64;  ///< Longest accepted target text, in characters (maxLength).
};

/// Checks an LVLM reply (the content string) strictly and turns it into a Decomposition.
/// Rejected (kParse, the message says why): not JSON; not an object; unknown or missing keys;
/// wrong types; empty, too long or control-character texts; an empty or too long target list;
/// an unknown kind or relation; not exactly one primary target, or its text differs from
/// "primary"; a relation on the primary or none on another target; a primary or explicit target
/// whose words are not in the instruction (an implied primary is allowed only when the
/// instruction is a demand); a target the instruction puts under a non-proximity relation
/// ("not in the bathroom") that the reply relates by a proximity one.
/// Optional "relations" (issue 17; without it they are derived from the targets as the rules do):
/// rejected when not an array of at most max_targets exact {"kind", "relation", "related",
/// "radius_m"} objects, a kind that is not relationKindOf(relation) of a lexicon relation, a
/// related text that is not a non-primary target under that relation, not two texts for
/// "between" (one for the others; one or two for "other"), a radius not null or in (0, 100] m,
/// or a stated constraint of the reply missing from them.
/// `rules` is the rule-based result for the same instruction (nullptr if it failed).
/// Thread safe.
Expected<Decomposition> parseDecompositionReply(std::string_view content,
                                                const std::string& sanitised_instruction,
                                                const RuleDecomposer& rules_decomposer,
                                                const Decomposition* rules,
                                                const ReplyLimits& limits,
                                                const std::string& model);

/// What decomposeWithReport() did.
struct DecomposeReport {
  Decomposition decomposition;
  bool from_lvlm = false;
  std::string fallback_reason;  ///< Why the LVLM result was not used ("" if it was).
};

/// NOT thread safe (owns one LvlmClient).
class LvlmDecomposer final : public Decomposer {
 public:
  /// `prompts`: the "decompose" PromptSet; its user template must use {{instruction_json}}.
  /// The schema's relation enum is filled from the fallback's lexicon.
  LvlmDecomposer(std::unique_ptr<LvlmClient> client, RuleDecomposer fallback, PromptSet prompts,
                 ReplyLimits limits = {});

  /// The LVLM result if it passes the checks, else the rule-based one (logged at warn with the
  /// reason). Errors only for an instruction the sanitiser rejects, or when both fail.
  Expected<Decomposition> decompose(std::string_view instruction) override;
  Expected<DecomposeReport> decomposeWithReport(std::string_view instruction);

  /// The chat messages sent for an instruction (for tests: the instruction appears only as a
  /// JSON string value).
  Expected<nlohmann::json> buildMessages(const std::string& sanitised_instruction) const;
  const nlohmann::json& replySchema() const noexcept { return schema_; }
  LvlmClient& client() noexcept { return *client_; }

 private:
  std::unique_ptr<LvlmClient> client_;
  RuleDecomposer fallback_;
  PromptSet prompts_;
  ReplyLimits limits_;
  nlohmann::json schema_;
};

}  // namespace divnav
