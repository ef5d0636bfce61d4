#include "divnav/language/decomposition_json.hpp"

#include <algorithm>
#include <array>
#include <initializer_list>

namespace divnav {
namespace {

using nlohmann::json;

Status bad(const std::string& what) {
  return Status(ErrorCode::kParse, "decomposition JSON: " + what);
}

/// Checks that `obj` is an object with exactly the required keys plus optional ones.
Status checkKeys(const json& obj, const std::string& where,
                 std::initializer_list<const char*> required,
                 std::initializer_list<const char*> optional = {}) {
  if (!obj.is_object()) return bad(where + " must be an object");
  for (const char* key : required) {
    if (!obj.contains(key)) return bad(where + " has no '" + key + "'");
  }
  for (const auto& item : obj.items()) {
    const bool known = std::any_of(required.begin(), required.end(),
                                   [&](const char* k) { return item.key() == k; }) ||
                       std::any_of(optional.begin(), optional.end(),
                                   [&](const char* k) { return item.key() == k; });
    if (!known) return bad(where + " has an unknown key '" + item.key() + "'");
  }
  return Status::ok();
}

Status readString(const json& obj, const char* key, const std::string& where, std::string& out) {
  const json& v = obj.at(key);
  if (!v.is_string()) return bad(where + "." + key + " must be a string");
  out = v.get<std::string>();
  return Status::ok();
}

Status readBool(const json& obj, const char* key, const std::string& where, bool& out) {
  const json& v = obj.at(key);
  if (!v.is_boolean()) return bad(where + "." + key + " must be true or false");
  out = v.get<bool>();
  return Status::ok();
}

Status readStringArray(const json& v, const std::string& where, std::vector<std::string>& out) {
  if (!v.is_array()) return bad(where + " must be an array of strings");
  out.clear();
  for (const json& e : v) {
    if (!e.is_string()) return bad(where + " must be an array of strings");
    out.push_back(e.get<std::string>());
  }
  return Status::ok();
}

template <typename Json>
Json relationsToJson(const std::vector<RelationConstraint>& relations) {
  Json out = Json::array();
  for (const RelationConstraint& r : relations) {
    Json o = Json::object();
    o["kind"] = std::string(relationKindName(r.kind));
    o["relation"] = r.relation;
    o["related"] = r.related;
    o["radius_m"] = r.radius_m ? Json(*r.radius_m) : Json(nullptr);
    o["mapped"] = r.mapped;
    out.push_back(std::move(o));
  }
  return out;
}

Status readRelations(const json& v, std::vector<RelationConstraint>& out) {
  if (!v.is_array()) return bad("relations must be an array");
  out.clear();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string where = "relations[" + std::to_string(i) + "]";
    const json& r = v[i];
    if (Status s = checkKeys(r, where, {"kind", "relation", "related", "radius_m", "mapped"}); !s) {
      return s;
    }
    RelationConstraint c;
    std::string kind;
    if (Status s = readString(r, "kind", where, kind); !s) return s;
    const auto k = relationKindFromName(kind);
    if (!k) return bad(where + ".kind '" + kind + "' is not a relation kind");
    c.kind = *k;
    if (Status s = readString(r, "relation", where, c.relation); !s) return s;
    if (c.relation.empty()) return bad(where + ".relation is empty");
    if (relationKindOf(c.relation) != c.kind) {
      return bad(where + ".kind '" + kind + "' does not match relation '" + c.relation + "'");
    }
    if (Status s = readStringArray(r.at("related"), where + ".related", c.related); !s) return s;
    if (c.related.empty() || c.related.size() > 2) {
      return bad(where + ".related must have 1 or 2 texts");
    }
    if (std::any_of(c.related.begin(), c.related.end(), [](const auto& t) { return t.empty(); })) {
      return bad(where + ".related has an empty text");
    }
    const json& radius = r.at("radius_m");
    if (!radius.is_null()) {
      if (!radius.is_number()) return bad(where + ".radius_m must be a number or null");
      // Checked as the float it is kept as (a tiny double would round to 0).
      const auto m = static_cast<float>(radius.get<double>());
      if (!(m > 0.0f) || m > 100.0f) return bad(where + ".radius_m must be in (0, 100]");
      c.radius_m = m;
    }
    if (Status s = readBool(r, "mapped", where, c.mapped); !s) return s;
    const bool can_map =
        isMappedRelation(c.kind) && (c.kind != RelationKind::kBetween || c.related.size() == 2);
    if (c.mapped != can_map) {
      return bad(where + ".mapped must be " + (can_map ? "true" : "false") + " for kind '" + kind +
                 "' with " + std::to_string(c.related.size()) + " related text(s)");
    }
    out.push_back(std::move(c));
  }
  return Status::ok();
}

}  // namespace

json decompositionToJson(const Decomposition& d) {
  json targets = json::array();
  for (const DecomposedTarget& t : d.targets) {
    targets.push_back({{"text", t.text},
                       {"kind", targetKindName(t.kind)},
                       {"relation", t.relation},
                       {"proximity", t.proximity},
                       {"primary", t.is_primary},
                       {"attributes", t.attributes}});
  }
  json dropped = json::array();
  for (const DroppedTarget& t : d.dropped)
    dropped.push_back({{"text", t.text}, {"reason", t.reason}});
  return {{"instruction", d.instruction},
          {"primary", d.primary},
          {"targets", targets},
          {"query_set", d.query_set},
          {"dropped", dropped},
          {"source", d.source},
          {"relations", relationsToJson<json>(d.relations)},
          {"understood", d.understood},
          {"not_understood_reason", d.not_understood_reason}};
}

Expected<Decomposition> decompositionFromJson(const json& j) {
  if (Status s = checkKeys(j, "the top level",
                           {"instruction", "primary", "targets", "query_set", "dropped", "source"},
                           {"relations", "understood", "not_understood_reason"});
      !s) {
    return s;
  }
  Decomposition d;
  if (Status s = readString(j, "instruction", "", d.instruction); !s) return s;
  if (Status s = readString(j, "primary", "", d.primary); !s) return s;
  if (Status s = readString(j, "source", "", d.source); !s) return s;
  if (Status s = readStringArray(j.at("query_set"), "query_set", d.query_set); !s) return s;
  // Issue 17's fields are optional (older files have none of them).
  if (j.contains("understood")) {
    if (Status s = readBool(j, "understood", "", d.understood); !s) return s;
  }
  if (j.contains("not_understood_reason")) {
    if (Status s = readString(j, "not_understood_reason", "", d.not_understood_reason); !s) {
      return s;
    }
  }
  if (j.contains("relations")) {
    if (Status s = readRelations(j.at("relations"), d.relations); !s) return s;
  }
  const json& targets = j.at("targets");
  if (!d.understood) {
    // Not understood: nothing to search for, and the reason says why.
    if (d.not_understood_reason.empty()) return bad("not understood but no not_understood_reason");
    if (!d.primary.empty() || !targets.is_array() || !targets.empty() || !d.query_set.empty() ||
        !d.relations.empty()) {
      return bad(
          "a decomposition that is not understood has an empty primary, targets, "
          "query_set and relations");
    }
  } else if (!d.not_understood_reason.empty()) {
    return bad("not_understood_reason is set but understood is true");
  }
  if (!targets.is_array() || (d.understood && targets.empty())) {
    return bad("targets must be a non-empty array");
  }
  int primaries = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::string where = "targets[" + std::to_string(i) + "]";
    const json& t = targets[i];
    if (Status s = checkKeys(t, where, {"text", "kind", "relation", "proximity", "primary"},
                             {"attributes"});
        !s) {
      return s;
    }
    DecomposedTarget target;
    std::string kind;
    if (Status s = readString(t, "text", where, target.text); !s) return s;
    if (Status s = readString(t, "kind", where, kind); !s) return s;
    if (Status s = readString(t, "relation", where, target.relation); !s) return s;
    if (Status s = readBool(t, "proximity", where, target.proximity); !s) return s;
    if (Status s = readBool(t, "primary", where, target.is_primary); !s) return s;
    if (t.contains("attributes")) {
      if (Status s = readStringArray(t.at("attributes"), where + ".attributes", target.attributes);
          !s) {
        return s;
      }
    }
    if (kind == "explicit") {
      target.kind = TargetKind::kExplicit;
    } else if (kind == "inferred") {
      target.kind = TargetKind::kInferred;
    } else if (kind == "implied") {
      target.kind = TargetKind::kImplied;
    } else {
      return bad(where + ".kind must be explicit, inferred or implied, not '" + kind + "'");
    }
    if (target.text.empty()) return bad(where + ".text is empty");
    if (target.is_primary) {
      ++primaries;
      if (target.text != d.primary) {
        return bad(where + " is the primary target but its text '" + target.text +
                   "' differs from primary '" + d.primary + "'");
      }
    }
    d.targets.push_back(std::move(target));
  }
  if (d.understood && primaries != 1) {
    return bad("exactly one target must be primary, found " + std::to_string(primaries));
  }
  if (d.understood && (d.query_set.empty() || d.query_set.front() != d.primary)) {
    return bad("query_set must start with the primary target '" + d.primary + "'");
  }
  const json& dropped = j.at("dropped");
  if (!dropped.is_array()) return bad("dropped must be an array");
  for (std::size_t i = 0; i < dropped.size(); ++i) {
    const std::string where = "dropped[" + std::to_string(i) + "]";
    if (Status s = checkKeys(dropped[i], where, {"text", "reason"}); !s) return s;
    DroppedTarget t;
    if (Status s = readString(dropped[i], "text", where, t.text); !s) return s;
    if (Status s = readString(dropped[i], "reason", where, t.reason); !s) return s;
    d.dropped.push_back(std::move(t));
  }
  return d;
}

Expected<Decomposition> decompositionFromJsonString(std::string_view text) {
  const json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded()) return bad("not valid JSON");
  return decompositionFromJson(j);
}

std::string decompositionToJsonString(const Decomposition& d, int indent) {
  // Same content as decompositionToJson, in the documented field order (for people reading it).
  using ordered = nlohmann::ordered_json;
  ordered targets = ordered::array();
  for (const DecomposedTarget& t : d.targets) {
    ordered o;
    o["text"] = t.text;
    o["kind"] = targetKindName(t.kind);
    o["relation"] = t.relation;
    o["proximity"] = t.proximity;
    o["primary"] = t.is_primary;
    o["attributes"] = t.attributes;
    targets.push_back(std::move(o));
  }
  ordered dropped = ordered::array();
  for (const DroppedTarget& t : d.dropped) {
    ordered o;
    o["text"] = t.text;
    o["reason"] = t.reason;
    dropped.push_back(std::move(o));
  }
  ordered out;
  out["instruction"] = d.instruction;
  out["primary"] = d.primary;
  out["targets"] = std::move(targets);
  out["query_set"] = d.query_set;
  out["dropped"] = std::move(dropped);
  out["source"] = d.source;
  out["relations"] = relationsToJson<ordered>(d.relations);
  out["understood"] = d.understood;
  out["not_understood_reason"] = d.not_understood_reason;
  return out.dump(indent, ' ', true, ordered::error_handler_t::replace);
}

}  // namespace divnav
