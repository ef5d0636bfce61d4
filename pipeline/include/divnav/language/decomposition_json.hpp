#pragma once
/// @file decomposition_json.hpp
/// JSON form of a Decomposition, both ways. Field names (all required on input unless noted):
///   {"instruction": str, "primary": str,
///    "targets": [{"text": str, "kind": "explicit"|"inferred"|"implied", "relation": str,
///                 "proximity": bool, "primary": bool, "attributes": [str] (optional)}],
///    "query_set": [str], "dropped": [{"text": str, "reason": str}], "source": str,
///    "relations": [{"kind": relationKindName(), "relation": str, "related": [str] (1 or 2),
///                   "radius_m": number in (0, 100] | null, "mapped": bool}]   (optional),
///    "understood": bool (optional, default true), "not_understood_reason": str (optional)}
/// Issue 17's three fields are written always and optional on input (older files parse as
/// before). A relation's kind must be relationKindOf(relation) and `mapped` must be what the kind
/// and the number of related texts give. Not understood: primary "", targets, query_set and
/// relations empty, a non-empty reason; understood: no reason.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "divnav/core/status.hpp"
#include "divnav/language/decomposition.hpp"

namespace divnav {

/// Serialises every field. Thread safe.
nlohmann::json decompositionToJson(const Decomposition& decomposition);

/// Parses and checks a JSON value: every field present with the right type, known kinds, exactly
/// one primary target whose text equals `primary`, and `query_set` non-empty with the primary
/// first. Unknown keys are an error. Never throws. Thread safe.
Expected<Decomposition> decompositionFromJson(const nlohmann::json& json);

/// Same as decompositionFromJson on text; a parse error gives ErrorCode::kParse. Thread safe.
Expected<Decomposition> decompositionFromJsonString(std::string_view text);

/// `decompositionToJson(d).dump(indent)`; non-ASCII is written as \u escapes. Thread safe.
std::string decompositionToJsonString(const Decomposition& decomposition, int indent = -1);

}  // namespace divnav
