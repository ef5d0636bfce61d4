#pragma once
/// @file relation_kind.hpp
/// The kind of a spatial relation, as the map operators (query/relation_operators.hpp) and the
/// validator see it. Header-only (like statedConstraints()): the query library and the simulated
/// validator use it without linking the language library.
///
/// Kinds and their phrasings (a negation word in front flips the proximity ones):
///  - kProximity (mapped: Q): in, on, on top of, inside, near, next to, by, at, with, under ...
///  - kNegativeContainment (mapped): not in, not inside, not within, outside, outside of, not on
///  - kNegativeProximity (mapped): not near, not next to, not by, away from, apart from, without
///  - kFarFrom (mapped): far from, far away from
///  - kBetween (mapped when it has two texts): between ... and ...
///  - kDirectional (not mapped): left of, to the left of, right of, in front of, behind (negated
///    too)
///  - kOther (not mapped): a negated "between", or an empty relation
///
/// "Mapped" means a map operator exists: proximity is the paper's intersection (the related text
/// is in Q), the negative, far-from and between kinds are the operators of relation_operators.hpp.
/// Directional relations depend on where the agent looks from; they are kept for validation only.
/// Note: the rule lexicon marks the directional phrases (and "between") proximity, so their
/// related texts stay in Q exactly as in DIV-Nav-as-published; the kind only adds information.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace divnav {

enum class RelationKind : std::uint8_t {
  kProximity,            ///< The paper's relations: the related text is intersected (in Q).
  kNegativeContainment,  ///< "not in R", "outside R": penalise cells in (or next to) R.
  kNegativeProximity,    ///< "not near X", "away from X", "without X": penalise cells near X.
  kFarFrom,              ///< "far from X": reward distance from X, saturating.
  kBetween,              ///< "between X and Y": reward the band around the segment of the peaks.
  kDirectional,          ///< "left of", "in front of", "behind": validation only, not mapped.
  kOther,                ///< Not modelled ("not between"): validation only, not mapped.
};

/// "proximity", "negative_containment", "negative_proximity", "far_from", "between",
/// "directional", "other" (the JSON spelling). Thread safe.
constexpr std::string_view relationKindName(RelationKind kind) noexcept {
  switch (kind) {
    case RelationKind::kProximity:
      return "proximity";
    case RelationKind::kNegativeContainment:
      return "negative_containment";
    case RelationKind::kNegativeProximity:
      return "negative_proximity";
    case RelationKind::kFarFrom:
      return "far_from";
    case RelationKind::kBetween:
      return "between";
    case RelationKind::kDirectional:
      return "directional";
    case RelationKind::kOther:
      return "other";
  }
  return "other";
}

inline constexpr std::array<RelationKind, 7> kAllRelationKinds = {
    RelationKind::kProximity,
    RelationKind::kNegativeContainment,
    RelationKind::kNegativeProximity,
    RelationKind::kFarFrom,
    RelationKind::kBetween,
    RelationKind::kDirectional,
    RelationKind::kOther};

/// Inverse of relationKindName(); nullopt for any other text. Thread safe.
constexpr std::optional<RelationKind> relationKindFromName(std::string_view name) noexcept {
  for (const RelationKind k : kAllRelationKinds) {
    if (relationKindName(k) == name) return k;
  }
  return std::nullopt;
}

/// True if a map operator exists for the kind (see the table above). Thread safe.
constexpr bool isMappedRelation(RelationKind kind) noexcept {
  return kind != RelationKind::kDirectional && kind != RelationKind::kOther;
}

namespace relation_kind_detail {

inline constexpr std::array<std::string_view, 6> kNegations = {"not",    "n't",   "isn't",
                                                               "aren't", "never", "no longer"};
inline constexpr std::array<std::string_view, 6> kDirectional = {
    "left of", "to the left of", "right of", "to the right of", "in front of", "behind"};
inline constexpr std::array<std::string_view, 5> kContainment = {"in", "inside", "inside of",
                                                                 "within", "into"};
/// Phrases that are negative by themselves (not by a negation word).
struct FixedKind {
  std::string_view phrase;
  RelationKind kind;
};
inline constexpr std::array<FixedKind, 12> kFixed = {{
    {"outside", RelationKind::kNegativeContainment},
    {"outside of", RelationKind::kNegativeContainment},
    {"not in", RelationKind::kNegativeContainment},
    {"not inside", RelationKind::kNegativeContainment},
    {"not within", RelationKind::kNegativeContainment},
    {"not on", RelationKind::kNegativeContainment},
    {"away from", RelationKind::kNegativeProximity},
    {"apart from", RelationKind::kNegativeProximity},
    {"without", RelationKind::kNegativeProximity},
    {"far from", RelationKind::kFarFrom},
    {"far away from", RelationKind::kFarFrom},
    {"between", RelationKind::kBetween},
}};

template <std::size_t N>
constexpr bool contains(const std::array<std::string_view, N>& list, std::string_view s) noexcept {
  for (std::string_view e : list) {
    if (e == s) return true;
  }
  return false;
}

/// `relation` without a leading negation word and the space after it; `negated` says if one was
/// there.
constexpr std::string_view stripNegation(std::string_view relation, bool& negated) noexcept {
  negated = false;
  for (std::string_view neg : kNegations) {
    if (relation.size() > neg.size() + 1 && relation.substr(0, neg.size()) == neg &&
        relation[neg.size()] == ' ') {
      negated = true;
      return relation.substr(neg.size() + 1);
    }
  }
  return relation;
}

}  // namespace relation_kind_detail

/// The kind of a relation phrase as the decomposers write it: lower-case words separated by
/// single spaces, optionally after one negation word ("not near", "isn't in"). Fixed phrases
/// first ("not in", "outside of", "far from"); then a negation in front of a containment phrase
/// ("not inside", "not within") gives kNegativeContainment, in front of "far from" kProximity,
/// in front of "between" kOther, in front of a directional phrase kDirectional, in front of any
/// other phrase kNegativeProximity ("not near", "not next to", "isn't by"); without a negation a
/// directional phrase is kDirectional and anything else kProximity. An empty text is kOther.
/// Which phrases exist at all is the lexicon's business (Lexicon::relationProximity). Thread safe.
constexpr RelationKind relationKindOf(std::string_view relation) noexcept {
  using namespace relation_kind_detail;
  if (relation.empty()) return RelationKind::kOther;
  for (const FixedKind& f : kFixed) {
    if (f.phrase == relation) return f.kind;
  }
  bool negated = false;
  const std::string_view base = stripNegation(relation, negated);
  if (contains(kDirectional, base)) return RelationKind::kDirectional;
  if (!negated) return RelationKind::kProximity;
  if (contains(kContainment, base)) return RelationKind::kNegativeContainment;
  for (const FixedKind& f : kFixed) {
    if (f.phrase != base) continue;
    switch (f.kind) {
      case RelationKind::kFarFrom:              // "not far from" is near
      case RelationKind::kNegativeContainment:  // "not outside" is inside
      case RelationKind::kNegativeProximity:    // "not away from", "not without"
        return RelationKind::kProximity;
      default:
        return RelationKind::kOther;  // "not between"
    }
  }
  return RelationKind::kNegativeProximity;
}

}  // namespace divnav
