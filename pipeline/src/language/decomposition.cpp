#include "divnav/language/decomposition.hpp"

#include <algorithm>

namespace divnav {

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
