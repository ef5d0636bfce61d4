#pragma once
/// @file decomposition.hpp
/// The result of decomposing a natural-language instruction (paper section III-C).

#include <string>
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

}  // namespace divnav
