#pragma once
/// @file lexicon.hpp
/// The word lists of the rule-based decomposer, loaded from a YAML data file that users extend
/// (deploy/language/lexicon.yaml; format in docs/language.md).

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav {

/// A phrase is a sequence of lower-case words, e.g. {"in", "front", "of"}.
using Phrase = std::vector<std::string>;

struct RelationEntry {
  Phrase phrase;
  bool proximity = true;  ///< Kept in the query set Q if true.
};

struct DemandEntry {
  std::vector<Phrase> triggers;  ///< Any of them marks the demand ("on fire").
  std::string object;            ///< The implied object ("fire extinguisher").
};

/// One word of a need's word set: `word` itself (or its plural), or with `prefix` every word
/// that starts with `word` ("charg*").
struct NeedWord {
  std::string word;
  bool prefix = false;
};

/// A need and the object that meets it (issue 17, the wider demand lexicon): any of the word
/// sets matches when all its words occur in the instruction, in any order.
struct NeedEntry {
  std::vector<std::vector<NeedWord>> word_sets;
  std::string object;
};

/// Immutable after loading: every const method is thread safe.
class Lexicon {
 public:
  /// Loads a lexicon file. Errors: kIo if it cannot be read, kParse if it is not valid YAML or does
  /// not follow the format (the message names the key and what was expected). Thread safe.
  static Expected<Lexicon> loadFile(const std::string& path);
  /// Same from YAML text; `origin` names the source in error messages. Thread safe.
  static Expected<Lexicon> fromYamlString(std::string_view yaml,
                                          std::string_view origin = "<string>");

  const std::vector<RelationEntry>& relations() const noexcept { return relations_; }
  const std::vector<Phrase>& negations() const noexcept { return negations_; }
  const std::vector<Phrase>& commandPrefixes() const noexcept { return command_prefixes_; }
  const std::vector<DemandEntry>& demands() const noexcept { return demands_; }
  const std::vector<Phrase>& demandCues() const noexcept { return demand_cues_; }
  /// Optional key `needs` (empty when absent).
  const std::vector<NeedEntry>& needs() const noexcept { return needs_; }

  bool isDeterminer(std::string_view word) const;
  bool isFiller(std::string_view word) const;
  bool isAttribute(std::string_view word) const;
  /// A word of a sentence, not of an object name (optional key `clause_words`: "i", "where").
  bool isClauseWord(std::string_view word) const;
  /// The need whose word set matches `words` (lower-case instruction words) with the most words;
  /// ties go to the earlier entry. nullptr if none. Thread safe.
  const NeedEntry* findNeed(const std::vector<std::string>& words) const;
  /// `text` is a place name ("living room"); a plural ("kitchens") matches too.
  bool isPlace(std::string_view text) const;
  /// Proximity flag of a relation phrase ("next to"); a negated phrase ("not near") flips the flag
  /// of the phrase after the negation. nullopt when the relation is not in the lexicon.
  std::optional<bool> relationProximity(std::string_view relation) const;
  /// The inferred place of an object ("towel" -> "bathroom"): whole text first, then its last
  /// word, each also without a plural "s"/"es". Empty when none.
  std::string inferredPlace(std::string_view object) const;
  /// Every relation phrase joined with spaces, longest first (for the LVLM schema's enum).
  std::vector<std::string> relationNames() const;

 private:
  std::vector<RelationEntry> relations_;
  std::vector<Phrase> negations_;
  std::vector<Phrase> command_prefixes_;
  std::vector<std::string> determiners_;
  std::vector<std::string> fillers_;
  std::vector<std::string> attributes_;
  std::vector<std::string> places_;
  std::map<std::string, std::string, std::less<>> inferred_places_;
  std::vector<DemandEntry> demands_;
  std::vector<Phrase> demand_cues_;
  std::vector<std::string> clause_words_;
  std::vector<NeedEntry> needs_;
};

/// Lower-cases ASCII letters and splits on anything that is not a letter, digit, apostrophe,
/// hyphen or a non-ASCII byte ("The blue-ish rug!" -> {"the", "blue-ish", "rug"}). Thread safe.
std::vector<std::string> tokenizeWords(std::string_view text);

/// The singular guess used for matching: "towels" -> "towel", "boxes" -> "box", "glass" stays.
std::string singularGuess(std::string_view word);

/// Joins words with single spaces.
std::string joinWords(const std::vector<std::string>& words, std::size_t begin, std::size_t end);

}  // namespace divnav
