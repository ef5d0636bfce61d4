#pragma once
/// @file decomposition.hpp
/// The result of decomposing a natural-language instruction (paper section III-C).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "divnav/language/relation_kind.hpp"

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

/// A relation the instruction states, typed (issue 17; beyond the paper, which drops the
/// non-proximity ones). Additive: `targets`, `query_set` and `dropped` are what they were before,
/// so DIV-Nav-as-published is unchanged; the query stage may apply the mapped kinds as operators
/// (query/relation_operators.hpp) and the validator checks all of them.
struct RelationConstraint {
  RelationKind kind = RelationKind::kProximity;  ///< relationKindOf(relation).
  std::string relation;  ///< The phrase as in `targets` ("not in", "between", "far from").
  /// The related text(s), as the map would be queried with them: one; two for "between" (X, Y).
  /// A stated distance is taken out ("within 2 m of the sofa" -> "sofa", radius 2).
  std::vector<std::string> related;
  std::optional<float> radius_m;  ///< A stated distance in metres (> 0); none if not stated.
  /// isMappedRelation(kind), and for kBetween two related texts. False: validation only.
  bool mapped = true;
};

struct Decomposition {
  std::string instruction;                ///< The original instruction (sanitised).
  std::string primary;                    ///< T_hat's text ("" when not understood).
  std::vector<DecomposedTarget> targets;  ///< Every extracted target, primary included.
  std::vector<std::string> query_set;     ///< Q: texts the map is queried with, primary first.
  std::vector<DroppedTarget> dropped;     ///< Targets not in Q, with the reason.
  std::string source;                     ///< "rules" or "lvlm:<model>".
  /// The stated relations (explicit non-primary targets with a relation), in instruction order,
  /// "between" pairs merged; at most `max_targets` (the bound of Q).
  std::vector<RelationConstraint> relations;
  /// False when the decomposer found no object to search for: the primary would have been
  /// leftover words of a sentence ("phone is dead where can i charge"). Then `primary`,
  /// `targets`, `query_set` and `relations` are empty and `not_understood_reason` says why.
  bool understood = true;
  std::string not_understood_reason;  ///< "" when understood.
};

/// Fills `decomposition.relations` from its targets (what statedConstraints() returns, in order):
/// one RelationConstraint per target, kind relationKindOf(relation); consecutive "between" (or
/// "not between") targets become one constraint with two related texts; a leading distance in a
/// related text ("2 meters of sofa", "3 m from sink") becomes `radius_m` and is taken out of the
/// text, and a target that is only a distance ("least 3 meters" of "at least 3 meters away from
/// the stove") gives its radius to the next relation instead of a constraint of its own. At most
/// `max_relations` constraints. Used by both decomposers. Thread safe.
void buildRelations(Decomposition& decomposition, std::size_t max_relations);

/// A leading distance in words ("2 meters", "at least 1 5 m" from "1.5 m", "three feet"):
/// the distance in metres and the number of words it takes (with a following "of", "from" or
/// "away"); nullopt if `words` does not start with one. Units: m, meter(s), metre(s), cm,
/// centimeter(s), centimetre(s), ft, foot, feet; at most 100 m. Thread safe.
std::optional<std::pair<float, std::size_t>> leadingDistance(const std::vector<std::string>& words);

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
