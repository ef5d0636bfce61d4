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
  return {{"instruction", d.instruction}, {"primary", d.primary}, {"targets", targets},
          {"query_set", d.query_set},     {"dropped", dropped},   {"source", d.source}};
}

Expected<Decomposition> decompositionFromJson(const json& j) {
  if (Status s = checkKeys(j, "the top level",
                           {"instruction", "primary", "targets", "query_set", "dropped", "source"});
      !s) {
    return s;
  }
  Decomposition d;
  if (Status s = readString(j, "instruction", "", d.instruction); !s) return s;
  if (Status s = readString(j, "primary", "", d.primary); !s) return s;
  if (Status s = readString(j, "source", "", d.source); !s) return s;
  if (Status s = readStringArray(j.at("query_set"), "query_set", d.query_set); !s) return s;
  const json& targets = j.at("targets");
  if (!targets.is_array() || targets.empty()) return bad("targets must be a non-empty array");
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
  if (primaries != 1) {
    return bad("exactly one target must be primary, found " + std::to_string(primaries));
  }
  if (d.query_set.empty() || d.query_set.front() != d.primary) {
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
  return out.dump(indent, ' ', true, ordered::error_handler_t::replace);
}

}  // namespace divnav
