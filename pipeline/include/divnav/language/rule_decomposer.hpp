#pragma once
/// @file rule_decomposer.hpp
/// The offline default decomposer: tokens, relation phrases, negation, demands and a lexicon.
///
/// Rules, in order (docs/language.md has examples):
///  1. sanitise (instruction_sanitizer.hpp), tokenise, lower-case;
///  2. demand triggers ("on fire") are found first, longest first; a match makes the lexicon's
///     object the primary target (kind implied) and removes the trigger's words;
///  3. leading command phrases ("find me", "please") are removed;
///  4. relation phrases split the rest into phrases; a negation word right before a relation
///     flips its proximity ("not near"); the first phrase is the primary target (unless a demand
///     matched, then it is ignored), each later phrase an explicit target related to the primary by
///     the relation before it; "between A and B" gives two targets;
///  5. determiners and edge fillers are removed; attribute words stay in the text and are listed;
///     other words pass through unchanged (fine-grained names: "birthday robot");
///  6. a single-object instruction that names no place gets the lexicon's inferred place
///     (kind inferred, relation "in");
///  7. Q = primary + proximity targets (no duplicates); the others go to `dropped` with a reason;
///  8. (issue 17) `relations`: every stated relation typed (buildRelations()); additive.
/// Not understood (issue 17, between 5 and 6): when no demand trigger matched and the primary
/// phrase has a clause word of the lexicon ("i", "where", "is": words of a sentence, not of an
/// object name), the lexicon's `needs` are tried (the object becomes the primary, kind implied,
/// related places kept); if none matches, the result has `understood = false`, the reason, and
/// empty primary, targets, Q and relations. A primary without a clause word is never affected.
/// Attribute decision: the primary keeps its attributes ("the blue rug" -> primary "blue rug",
/// attributes {"blue"}), because the map is queried with CLIP text and "blue rug" is the better
/// query; the head noun is the last word of the text.

#include <string_view>

#include "divnav/language/decomposer.hpp"
#include "divnav/language/instruction_sanitizer.hpp"
#include "divnav/language/lexicon.hpp"

namespace divnav {

struct RuleDecomposerConfig {
  SanitizeConfig sanitize;
  bool infer_places = true;     ///< Step 6 on/off.
  std::size_t max_targets = 8;  ///< Further targets are dropped ("too many targets").
};

/// Holds an immutable lexicon: decompose() is const and thread safe.
class RuleDecomposer final : public Decomposer {
 public:
  explicit RuleDecomposer(Lexicon lexicon, RuleDecomposerConfig config = {});

  /// Thread safe. Errors: kInvalidArgument (bad instruction, or no target found). An instruction
  /// that is not understood is a value with `understood == false`, not an error.
  Expected<Decomposition> decompose(std::string_view instruction) override;
  Expected<Decomposition> decomposeConst(std::string_view instruction) const;

  /// True if the (sanitised, any case) instruction contains a demand trigger or a demand cue.
  /// Thread safe.
  bool looksLikeDemand(std::string_view sanitised_instruction) const;

  const Lexicon& lexicon() const noexcept { return lexicon_; }
  const RuleDecomposerConfig& config() const noexcept { return config_; }

 private:
  Lexicon lexicon_;
  RuleDecomposerConfig config_;
};

/// Builds Q and `dropped` from `targets` (primary first): primary, then every proximity target
/// whose text is not already in Q; non-proximity targets and duplicates go to `dropped`.
/// Used by both decomposers so that they filter the same way. Thread safe.
void buildQuerySet(Decomposition& decomposition, std::size_t max_targets);

}  // namespace divnav
