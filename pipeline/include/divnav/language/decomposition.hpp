#pragma once
/// @file decomposition.hpp
/// The result of decomposing a natural-language instruction (paper section III-C).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace divnav {

/// Where a target came from (paper: T_expl, T_inferred, T_impl).
enum class TargetKind { kExplicit, kInferred, kImplied };

/// "explicit", "inferred", "implied" (the JSON spelling). Thread safe.
const char* targetKindName(TargetKind kind) noexcept;

struct DecomposedTarget {
  std::string text;  ///< Object or place phrase to query the map with, e.g. "table".
  TargetKind kind = TargetKind::kExplicit;
  bool is_primary = false;  ///< True for the primary target T_hat.
  std::string relation;     ///< Relation to the primary target ("on", "in", "not in"); "" for it.
  bool proximity = true;    ///< Whether `relation` is a proximity relation (kept in Q).
  /// Attribute words found in `text` ("blue" for "blue rug"). They stay in `text` too: the map is
  /// queried with the whole phrase. Informational; may be empty (always empty from an LVLM).
  std::vector<std::string> attributes;
};

struct DroppedTarget {
  std::string text;
  std::string reason;  ///< e.g. "non-proximity relation 'not in'".
};

struct Decomposition {
  std::string instruction;                ///< The original instruction (sanitised).
  std::string primary;                    ///< T_hat's text.
  std::vector<DecomposedTarget> targets;  ///< Every extracted target, primary included.
  std::vector<std::string> query_set;     ///< Q: texts the map is queried with, primary first.
  std::vector<DroppedTarget> dropped;     ///< Targets not in Q, with the reason.
  std::string source;                     ///< "rules" or "lvlm:<model>".
};

/// Which targets of a decomposition go into the query set Q.
enum class QueryScope : std::uint8_t {
  kAll,      ///< DIV-Nav: the primary and every proximity target (explicit, inferred, implied).
  kStated,   ///< The primary and the proximity targets the instruction states (kind explicit);
             ///< inferred places and implied objects are left out (ablation).
  kPrimary,  ///< The primary target alone: the OneMap baseline ("provided with the primary
             ///< target via our decomposition module", paper IV).
};

/// "all", "stated", "primary". Thread safe.
const char* queryScopeName(QueryScope scope) noexcept;
std::optional<QueryScope> queryScopeFromName(std::string_view name) noexcept;

/// Restricts Q to `scope` (kAll changes nothing); every text that leaves Q is listed in
/// `dropped` with the reason. `targets` are kept as they are: they are the decomposition, Q is
/// what the map is queried with. Thread safe.
void applyQueryScope(Decomposition& decomposition, QueryScope scope);

/// The constraints the instruction states, which validation checks (paper III-E: "the original
/// spatial constraint"): the non-primary targets of kind explicit with a relation, proximity or
/// not ("on the table", "not in the kitchen"). Inferred places and implied objects only steer the
/// search and are never constraints. Pointers into `decomposition.targets`. Thread safe.
/// (Inline: the simulated validator uses it without linking the language library.)
inline std::vector<const DecomposedTarget*> statedConstraints(const Decomposition& decomposition) {
  std::vector<const DecomposedTarget*> out;
  for (const DecomposedTarget& t : decomposition.targets) {
    if (!t.is_primary && t.kind == TargetKind::kExplicit && !t.relation.empty()) {
      out.push_back(&t);
    }
  }
  return out;
}

}  // namespace divnav
