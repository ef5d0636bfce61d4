#include "divnav/language/decomposition.hpp"

#include <algorithm>
#include <array>

namespace divnav {
namespace {

bool isDigits(const std::string& w) {
  return !w.empty() && w.size() <= 6 &&
         std::all_of(w.begin(), w.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::optional<float> numberWord(const std::string& w) {
  static constexpr std::array<std::string_view, 11> kWords = {
      "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"};
  for (std::size_t i = 0; i < kWords.size(); ++i) {
    if (w == kWords[i]) return static_cast<float>(i);
  }
  if (isDigits(w)) return static_cast<float>(std::stol(w));
  return std::nullopt;
}

std::optional<float> unitScale(const std::string& w) {
  if (w == "m" || w == "meter" || w == "meters" || w == "metre" || w == "metres") return 1.0f;
  if (w == "cm" || w == "centimeter" || w == "centimeters" || w == "centimetre" ||
      w == "centimetres") {
    return 0.01f;
  }
  if (w == "ft" || w == "foot" || w == "feet") return 0.3048f;
  return std::nullopt;
}

std::string joined(const std::vector<std::string>& words, std::size_t begin) {
  std::string out;
  for (std::size_t i = begin; i < words.size(); ++i) {
    if (!out.empty()) out.push_back(' ');
    out += words[i];
  }
  return out;
}

std::vector<std::string> splitWords(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == ' ') {
      if (!cur.empty()) out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

}  // namespace

std::optional<std::pair<float, std::size_t>> leadingDistance(
    const std::vector<std::string>& words) {
  static constexpr std::array<std::string_view, 12> kQualifiers = {
      "at",    "least",  "most", "more",          "less",    "than",
      "about", "around", "some", "approximately", "roughly", "over"};
  std::size_t i = 0;
  while (i < words.size() &&
         std::find(kQualifiers.begin(), kQualifiers.end(), words[i]) != kQualifiers.end()) {
    ++i;
  }
  if (i >= words.size()) return std::nullopt;
  auto value = numberWord(words[i]);
  if (!value) return std::nullopt;
  ++i;
  // "1.5 m" is tokenised as "1", "5", "m": a second digit group before the unit is the fraction.
  if (i + 1 < words.size() && isDigits(words[i - 1]) && isDigits(words[i]) &&
      unitScale(words[i + 1])) {
    float fraction = static_cast<float>(std::stol(words[i]));
    for (std::size_t k = 0; k < words[i].size(); ++k) fraction /= 10.0f;
    *value += fraction;
    ++i;
  }
  if (i >= words.size()) return std::nullopt;
  const auto scale = unitScale(words[i]);
  if (!scale) return std::nullopt;
  ++i;
  while (i < words.size() && (words[i] == "of" || words[i] == "from" || words[i] == "away")) ++i;
  const float metres = *value * *scale;
  if (!(metres > 0.0f) || metres > 100.0f) return std::nullopt;
  return std::make_pair(metres, i);
}

void buildRelations(Decomposition& d, std::size_t max_relations) {
  d.relations.clear();
  std::optional<float> pending_radius;
  bool previous_was_between = false;
  for (const DecomposedTarget* t : statedConstraints(d)) {
    const std::vector<std::string> words = splitWords(t->text);
    std::string related = t->text;
    std::optional<float> radius;
    if (const auto dist = leadingDistance(words)) {
      if (dist->second >= words.size()) {  // only a distance: it belongs to the next relation
        pending_radius = dist->first;
        previous_was_between = false;
        continue;
      }
      radius = dist->first;
      related = joined(words, dist->second);
    }
    if (!radius) radius = pending_radius;
    pending_radius.reset();
    const RelationKind kind = relationKindOf(t->relation);
    const bool between_like = t->relation == "between" || t->relation == "not between";
    if (between_like && previous_was_between && !d.relations.empty() &&
        d.relations.back().relation == t->relation && d.relations.back().related.size() == 1) {
      d.relations.back().related.push_back(std::move(related));
      previous_was_between = false;
      continue;
    }
    if (d.relations.size() >= max_relations) break;
    RelationConstraint c;
    c.kind = kind;
    c.relation = t->relation;
    c.related.push_back(std::move(related));
    c.radius_m = radius;
    d.relations.push_back(std::move(c));
    previous_was_between = between_like;
  }
  for (RelationConstraint& c : d.relations) {
    c.mapped =
        isMappedRelation(c.kind) && (c.kind != RelationKind::kBetween || c.related.size() == 2);
  }
}

const char* queryScopeName(QueryScope scope) noexcept {
  switch (scope) {
    case QueryScope::kAll:
      return "all";
    case QueryScope::kStated:
      return "stated";
    case QueryScope::kPrimary:
      return "primary";
  }
  return "all";
}

std::optional<QueryScope> queryScopeFromName(std::string_view name) noexcept {
  for (const QueryScope s : {QueryScope::kAll, QueryScope::kStated, QueryScope::kPrimary}) {
    if (name == queryScopeName(s)) return s;
  }
  return std::nullopt;
}

void applyQueryScope(Decomposition& d, QueryScope scope) {
  if (scope == QueryScope::kAll) return;
  // A text stays if the primary has it, or (kStated) an explicit non-primary target has it.
  const auto keep = [&](const std::string& text) {
    if (text == d.primary) return true;
    if (scope == QueryScope::kPrimary) return false;
    return std::any_of(d.targets.begin(), d.targets.end(), [&](const DecomposedTarget& t) {
      return !t.is_primary && t.kind == TargetKind::kExplicit && t.text == text;
    });
  };
  const std::string reason = scope == QueryScope::kPrimary
                                 ? "query scope 'primary': the primary target alone"
                                 : "query scope 'stated': not stated in the instruction";
  std::vector<std::string> kept;
  for (std::string& text : d.query_set) {
    if (keep(text)) {
      kept.push_back(std::move(text));
    } else {
      d.dropped.push_back({std::move(text), reason});
    }
  }
  d.query_set = std::move(kept);
}

}  // namespace divnav
