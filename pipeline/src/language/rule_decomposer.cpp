#include "divnav/language/rule_decomposer.hpp"

#include <algorithm>
#include <optional>
#include <utility>

namespace divnav {
namespace {

/// Marks a position where removed words (a demand trigger) were: it ends a phrase.
const std::string kBoundary = "\x01";

bool matchesAt(const std::vector<std::string>& words, std::size_t at, const Phrase& phrase) {
  if (at + phrase.size() > words.size()) return false;
  return std::equal(phrase.begin(), phrase.end(), words.begin() + static_cast<std::ptrdiff_t>(at));
}

std::optional<std::size_t> findPhrase(const std::vector<std::string>& words, const Phrase& phrase) {
  for (std::size_t i = 0; i + phrase.size() <= words.size(); ++i) {
    if (matchesAt(words, i, phrase)) return i;
  }
  return std::nullopt;
}

struct RawPhrase {
  std::string relation;  ///< "" for the leading phrase and phrases after a boundary.
  bool proximity = true;
  std::vector<std::string> words;
};

struct DemandMatch {
  const DemandEntry* entry = nullptr;
  std::size_t at = 0;
  std::size_t length = 0;
};

std::optional<DemandMatch> findDemand(const Lexicon& lex, const std::vector<std::string>& words) {
  std::optional<DemandMatch> best;
  for (const DemandEntry& d : lex.demands()) {
    for (const Phrase& trigger : d.triggers) {
      const auto at = findPhrase(words, trigger);
      if (at && (!best || trigger.size() > best->length))
        best = DemandMatch{&d, *at, trigger.size()};
    }
  }
  return best;
}

/// Longest relation phrase at `at`, with an optional negation in front. Returns the number of
/// words consumed (0 if none) and fills relation/proximity.
std::size_t matchRelation(const Lexicon& lex, const std::vector<std::string>& words, std::size_t at,
                          std::string& relation, bool& proximity) {
  for (const RelationEntry& r : lex.relations()) {  // longest first
    if (matchesAt(words, at, r.phrase)) {
      relation = joinWords(r.phrase, 0, r.phrase.size());
      proximity = r.proximity;
      return r.phrase.size();
    }
  }
  for (const Phrase& neg : lex.negations()) {
    if (!matchesAt(words, at, neg)) continue;
    std::size_t next = at + neg.size();
    // "not be near", "isn't located near": skip fillers between the negation and the relation.
    while (next < words.size() && (lex.isFiller(words[next]) || words[next] == "be")) ++next;
    for (const RelationEntry& r : lex.relations()) {
      if (matchesAt(words, next, r.phrase)) {
        const std::string base = joinWords(r.phrase, 0, r.phrase.size());
        // "not not in" is not worth a special case: a negated negative becomes proximity.
        relation = "not " + base;
        proximity = !r.proximity;
        return next - at + r.phrase.size();
      }
    }
  }
  return 0;
}

/// Removes determiners anywhere and fillers at both edges.
std::vector<std::string> cleanPhrase(const Lexicon& lex, const std::vector<std::string>& words) {
  std::vector<std::string> out;
  for (const std::string& w : words) {
    if (!lex.isDeterminer(w)) out.push_back(w);
  }
  std::size_t b = 0;
  std::size_t e = out.size();
  while (b < e && (lex.isFiller(out[b]) || lex.isDeterminer(out[b]))) ++b;
  while (e > b && (lex.isFiller(out[e - 1]) || lex.isDeterminer(out[e - 1]))) --e;
  return {out.begin() + static_cast<std::ptrdiff_t>(b),
          out.begin() + static_cast<std::ptrdiff_t>(e)};
}

std::vector<std::string> attributesOf(const Lexicon& lex, const std::vector<std::string>& words) {
  std::vector<std::string> out;
  // The last word is the head noun: "light" in "the light" is not an attribute.
  for (std::size_t i = 0; i + 1 < words.size(); ++i) {
    if (lex.isAttribute(words[i])) out.push_back(words[i]);
  }
  return out;
}

}  // namespace

const char* targetKindName(TargetKind kind) noexcept {
  switch (kind) {
    case TargetKind::kExplicit:
      return "explicit";
    case TargetKind::kInferred:
      return "inferred";
    case TargetKind::kImplied:
      return "implied";
  }
  return "explicit";
}

void buildQuerySet(Decomposition& d, std::size_t max_targets) {
  d.query_set.clear();
  d.dropped.clear();
  for (const DecomposedTarget& t : d.targets) {
    if (t.is_primary) {
      d.query_set.push_back(t.text);
      break;
    }
  }
  for (const DecomposedTarget& t : d.targets) {
    if (t.is_primary) continue;
    if (!t.proximity) {
      d.dropped.push_back({t.text, "non-proximity relation '" + t.relation + "'"});
    } else if (std::find(d.query_set.begin(), d.query_set.end(), t.text) != d.query_set.end()) {
      d.dropped.push_back({t.text, "duplicate of a target already in the query set"});
    } else if (d.query_set.size() >= max_targets) {
      d.dropped.push_back({t.text, "more than " + std::to_string(max_targets) + " targets"});
    } else {
      d.query_set.push_back(t.text);
    }
  }
}

RuleDecomposer::RuleDecomposer(Lexicon lexicon, RuleDecomposerConfig config)
    : lexicon_(std::move(lexicon)), config_(std::move(config)) {
  if (config_.max_targets == 0) config_.max_targets = 1;
}

Expected<Decomposition> RuleDecomposer::decompose(std::string_view instruction) {
  return decomposeConst(instruction);
}

bool RuleDecomposer::looksLikeDemand(std::string_view sanitised_instruction) const {
  const std::vector<std::string> words = tokenizeWords(sanitised_instruction);
  if (findDemand(lexicon_, words)) return true;
  for (const Phrase& cue : lexicon_.demandCues()) {
    if (findPhrase(words, cue)) return true;
  }
  return false;
}

Expected<Decomposition> RuleDecomposer::decomposeConst(std::string_view instruction) const {
  auto sanitised = sanitizeInstruction(instruction, config_.sanitize);
  if (!sanitised) return sanitised.status();
  Decomposition d;
  d.instruction = std::move(*sanitised);
  d.source = "rules";

  std::vector<std::string> words = tokenizeWords(d.instruction);

  // 1. Leading command phrases, repeatedly ("please find me").
  for (bool stripped = true; stripped;) {
    stripped = false;
    for (const Phrase& p : lexicon_.commandPrefixes()) {  // longest first
      if (matchesAt(words, 0, p)) {
        words.erase(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(p.size()));
        stripped = true;
        break;
      }
    }
  }

  // 2. Demands: the trigger's words are replaced by a phrase boundary.
  const auto demand = findDemand(lexicon_, words);
  if (demand) {
    words.erase(words.begin() + static_cast<std::ptrdiff_t>(demand->at),
                words.begin() + static_cast<std::ptrdiff_t>(demand->at + demand->length));
    words.insert(words.begin() + static_cast<std::ptrdiff_t>(demand->at), kBoundary);
  }

  // 3. Split on relation phrases and boundaries.
  std::vector<RawPhrase> phrases(1);
  for (std::size_t i = 0; i < words.size();) {
    if (words[i] == kBoundary) {
      phrases.push_back({});
      ++i;
      continue;
    }
    std::string relation;
    bool proximity = true;
    const std::size_t used = matchRelation(lexicon_, words, i, relation, proximity);
    if (used > 0) {
      phrases.push_back({relation, proximity, {}});
      i += used;
      continue;
    }
    phrases.back().words.push_back(words[i]);
    ++i;
  }

  // 4. Clean the phrases; "between A and B" gives two.
  std::vector<RawPhrase> cleaned;
  for (RawPhrase& p : phrases) {
    std::vector<std::vector<std::string>> parts;
    if (p.relation == "between" || p.relation == "not between") {
      parts.emplace_back();
      for (const std::string& w : p.words) {
        if (w == "and") {
          parts.emplace_back();
        } else {
          parts.back().push_back(w);
        }
      }
    } else {
      parts.push_back(p.words);
    }
    for (const auto& part : parts) {
      RawPhrase c{p.relation, p.proximity, cleanPhrase(lexicon_, part)};
      if (!c.words.empty()) cleaned.push_back(std::move(c));
    }
  }

  // 5. The primary target and the explicit targets.
  std::size_t first_related = 0;
  if (demand) {
    DecomposedTarget primary;
    primary.text = demand->entry->object;
    primary.kind = TargetKind::kImplied;
    primary.is_primary = true;
    primary.relation = "";
    d.targets.push_back(std::move(primary));
    // The unrelated phrases of a demand are the statement of the need ("the room is"): skipped.
  } else {
    if (cleaned.empty()) {
      return Status(ErrorCode::kInvalidArgument,
                    "instruction '" + d.instruction + "' names no target object");
    }
    // The first phrase is the primary target; if the instruction starts with a relation
    // ("next to the sofa") the first related phrase is promoted.
    DecomposedTarget primary;
    primary.text = joinWords(cleaned[0].words, 0, cleaned[0].words.size());
    primary.attributes = attributesOf(lexicon_, cleaned[0].words);
    primary.is_primary = true;
    d.targets.push_back(std::move(primary));
    first_related = 1;
  }
  for (std::size_t i = first_related; i < cleaned.size(); ++i) {
    const RawPhrase& p = cleaned[i];
    if (p.relation.empty()) continue;  // words around a demand trigger
    DecomposedTarget t;
    t.text = joinWords(p.words, 0, p.words.size());
    t.kind = TargetKind::kExplicit;
    t.relation = p.relation;
    t.proximity = p.proximity;
    t.attributes = attributesOf(lexicon_, p.words);
    if (t.text == d.targets.front().text) {
      d.dropped.push_back({t.text, "same as the primary target"});
      continue;
    }
    d.targets.push_back(std::move(t));
  }
  d.primary = d.targets.front().text;

  // 5b. (issue 17) A primary with a clause word is leftover words of a sentence, not an object
  // name: a need of the wider demand lexicon answers it (the same as a demand: the object is the
  // primary, kind implied, related places kept), or the instruction is not understood. An
  // instruction whose primary has no clause word is not affected.
  if (!demand) {
    const std::vector<std::string> primary_words = tokenizeWords(d.primary);
    const auto clause =
        std::find_if(primary_words.begin(), primary_words.end(),
                     [&](const std::string& w) { return lexicon_.isClauseWord(w); });
    if (clause != primary_words.end()) {
      const NeedEntry* need = lexicon_.findNeed(words);
      if (need == nullptr) {
        const std::string reason = "'" + d.primary + "' is not an object name (it has '" + *clause +
                                   "', a word of a sentence) and no demand or need of the " +
                                   "lexicon matches the instruction";
        Decomposition out;
        out.instruction = std::move(d.instruction);
        out.source = std::move(d.source);
        out.understood = false;
        out.not_understood_reason = reason;
        return out;
      }
      d.targets.clear();
      d.dropped.clear();
      DecomposedTarget primary;
      primary.text = need->object;
      primary.kind = TargetKind::kImplied;
      primary.is_primary = true;
      d.targets.push_back(std::move(primary));
      for (std::size_t i = 1; i < cleaned.size(); ++i) {
        const RawPhrase& p = cleaned[i];
        const std::string text = joinWords(p.words, 0, p.words.size());
        if (p.relation.empty() || !lexicon_.isPlace(text) || text == need->object) continue;
        DecomposedTarget t;
        t.text = text;
        t.kind = TargetKind::kExplicit;
        t.relation = p.relation;
        t.proximity = p.proximity;
        t.attributes = attributesOf(lexicon_, p.words);
        d.targets.push_back(std::move(t));
      }
      d.primary = d.targets.front().text;
    }
  }

  // 6. Inferred place for a lone object with no place named.
  if (config_.infer_places && d.targets.size() == 1 && d.dropped.empty() &&
      !lexicon_.isPlace(d.primary)) {
    const std::string place = lexicon_.inferredPlace(d.primary);
    if (!place.empty() && place != d.primary) {
      DecomposedTarget t;
      t.text = place;
      t.kind = TargetKind::kInferred;
      t.relation = "in";
      t.proximity = true;
      d.targets.push_back(std::move(t));
    }
  }

  // 7. Q and the dropped list (keeping the "same as primary" entries found above).
  std::vector<DroppedTarget> early = std::move(d.dropped);
  buildQuerySet(d, config_.max_targets);
  d.dropped.insert(d.dropped.begin(), early.begin(), early.end());
  // 8. (issue 17) The stated relations, typed; additive (Q and `dropped` are as above).
  buildRelations(d, config_.max_targets);
  return d;
}

}  // namespace divnav
