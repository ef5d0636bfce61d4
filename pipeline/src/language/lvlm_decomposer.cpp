#include "divnav/language/lvlm_decomposer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <set>
#include <utility>

namespace divnav {
namespace {

using nlohmann::json;

Status reject(const std::string& why) {
  return Status(ErrorCode::kParse, "LVLM reply rejected: " + why);
}

Status checkExactKeys(const json& obj, const std::string& where,
                      std::initializer_list<const char*> keys) {
  if (!obj.is_object()) return reject(where + " is not an object");
  for (const char* k : keys) {
    if (!obj.contains(k)) return reject(where + " has no '" + k + "'");
  }
  for (const auto& item : obj.items()) {
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return item.key() == k; })) {
      return reject(where + " has an unknown key '" + item.key().substr(0, 40) + "'");
    }
  }
  return Status::ok();
}

/// Characters (UTF-8 code points) of s: what JSON Schema's maxLength counts, so a reply that
/// honours the schema is never refused for its length. 64 code points fit the 256-byte IDL texts.
std::size_t codePoints(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80 ? 1 : 0;
  return n;
}

/// A bounded text without control characters, normalised to lower-case words.
Expected<std::string> checkedText(const json& v, const std::string& where, std::size_t max_bytes) {
  if (!v.is_string()) return reject(where + " is not a string");
  const std::string raw = v.get<std::string>();
  if (raw.empty()) return reject(where + " is empty");
  if (codePoints(raw) > max_bytes) {
    return reject(where + " is longer than " + std::to_string(max_bytes) + " characters");
  }
  for (char c : raw) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) return reject(where + " contains control characters");
  }
  auto sanitised = sanitizeInstruction(raw);
  if (!sanitised) return reject(where + ": " + sanitised.status().message());
  const std::vector<std::string> words = tokenizeWords(*sanitised);
  if (words.empty()) return reject(where + " has no words");
  return joinWords(words, 0, words.size());
}

/// Every word of `text` (determiners aside) occurs in the instruction (plurals tolerated).
bool wordsInInstruction(const std::string& text, const std::set<std::string>& instruction_words,
                        const Lexicon& lex, std::string& missing) {
  for (const std::string& w : tokenizeWords(text)) {
    if (lex.isDeterminer(w)) continue;
    if (instruction_words.count(w) == 0 && instruction_words.count(singularGuess(w)) == 0) {
      missing = w;
      return false;
    }
  }
  return true;
}

/// The reply's "relations": [{"kind", "relation", "related": [1 or 2 texts], "radius_m"}].
/// Strict: exact keys; a known kind that is relationKindOf(relation) for a lexicon relation; each
/// related text the text of a non-primary target of the reply under that relation; two texts for
/// "between", one otherwise (one or two for kind "other"); radius null or in (0, 100] m; at most
/// max_targets items; and every stated constraint of the reply (an explicit non-primary target
/// with a relation) is in one of them.
Expected<std::vector<RelationConstraint>> parseReplyRelations(const json& v, const Decomposition& d,
                                                              const Lexicon& lex,
                                                              const ReplyLimits& limits) {
  if (!v.is_array()) return reject("relations is not an array");
  if (v.size() > limits.max_targets) {
    return reject("more than " + std::to_string(limits.max_targets) + " relations");
  }
  std::vector<RelationConstraint> out;
  std::set<std::string> covered;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string where = "relations[" + std::to_string(i) + "]";
    const json& r = v[i];
    if (Status s = checkExactKeys(r, where, {"kind", "relation", "related", "radius_m"}); !s) {
      return s;
    }
    RelationConstraint c;
    if (!r.at("kind").is_string()) return reject(where + ".kind is not a string");
    const auto kind = relationKindFromName(r.at("kind").get<std::string>());
    if (!kind) return reject(where + ".kind is not a relation kind");
    c.kind = *kind;
    if (!r.at("relation").is_string()) return reject(where + ".relation is not a string");
    const std::string relation = r.at("relation").get<std::string>();
    if (relation.empty() || codePoints(relation) > limits.max_text_bytes ||
        !lex.relationProximity(relation)) {
      return reject(where + ".relation is not a known relation");
    }
    c.relation = joinWords(tokenizeWords(relation), 0, tokenizeWords(relation).size());
    if (relationKindOf(c.relation) != c.kind) {
      return reject(where + ".kind '" + std::string(relationKindName(c.kind)) +
                    "' does not match relation '" + c.relation + "' (" +
                    std::string(relationKindName(relationKindOf(c.relation))) + ")");
    }
    const json& related = r.at("related");
    if (!related.is_array() || related.empty() || related.size() > 2) {
      return reject(where + ".related must be an array of 1 or 2 texts");
    }
    const std::size_t need = c.kind == RelationKind::kBetween ? 2 : 1;
    if (c.kind != RelationKind::kOther && related.size() != need) {
      return reject(where + ".related must have " + std::to_string(need) + " text(s)");
    }
    for (std::size_t k = 0; k < related.size(); ++k) {
      auto text = checkedText(related[k], where + ".related[" + std::to_string(k) + "]",
                              limits.max_text_bytes);
      if (!text) return text.status();
      const bool is_target =
          std::any_of(d.targets.begin(), d.targets.end(), [&](const DecomposedTarget& t) {
            return !t.is_primary && t.text == *text && t.relation == c.relation;
          });
      if (!is_target) {
        return reject(where + ": '" + *text + "' is not a target related by '" + c.relation + "'");
      }
      covered.insert(*text);
      c.related.push_back(std::move(*text));
    }
    const json& radius = r.at("radius_m");
    if (!radius.is_null()) {
      if (!radius.is_number()) return reject(where + ".radius_m is not a number or null");
      // Checked as the float it is kept as (a tiny double would round to 0).
      const auto m = static_cast<float>(radius.get<double>());
      if (!(m > 0.0f) || m > 100.0f) return reject(where + ".radius_m is not in (0, 100]");
      c.radius_m = m;
    }
    c.mapped =
        isMappedRelation(c.kind) && (c.kind != RelationKind::kBetween || c.related.size() == 2);
    out.push_back(std::move(c));
  }
  for (const DecomposedTarget* t : statedConstraints(d)) {
    if (covered.count(t->text) == 0) {
      return reject("the target '" + t->text + "' (" + t->relation + ") is missing from relations");
    }
  }
  return out;
}

}  // namespace

Expected<Decomposition> parseDecompositionReply(std::string_view content,
                                                const std::string& sanitised_instruction,
                                                const RuleDecomposer& rules_decomposer,
                                                const Decomposition* rules,
                                                const ReplyLimits& limits,
                                                const std::string& model) {
  const Lexicon& lex = rules_decomposer.lexicon();
  const json reply = json::parse(content.begin(), content.end(), nullptr, false);
  if (reply.is_discarded()) return reject("content is not valid JSON");
  if (!reply.is_object()) return reject("the reply is not an object");
  // "relations" (issue 17) is optional: a reply without it gets the relations derived from its
  // targets, as the rules do.
  json top = reply;
  const bool has_relations = top.contains("relations");
  if (has_relations) top.erase("relations");
  if (Status s = checkExactKeys(top, "the reply", {"primary", "targets"}); !s) return s;
  auto primary = checkedText(reply.at("primary"), "primary", limits.max_text_bytes);
  if (!primary) return primary.status();
  const json& targets = reply.at("targets");
  if (!targets.is_array()) return reject("targets is not an array");
  if (targets.empty()) return reject("targets is empty");
  if (targets.size() > limits.max_targets) {
    return reject("more than " + std::to_string(limits.max_targets) + " targets");
  }

  std::set<std::string> instruction_words;
  for (const std::string& w : tokenizeWords(sanitised_instruction)) {
    instruction_words.insert(w);
    instruction_words.insert(singularGuess(w));
  }

  Decomposition d;
  d.instruction = sanitised_instruction;
  d.source = "lvlm:" + (model.empty() ? std::string("default") : model);
  int primaries = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::string where = "targets[" + std::to_string(i) + "]";
    const json& t = targets[i];
    if (Status s = checkExactKeys(t, where, {"text", "kind", "relation", "primary"}); !s) return s;
    DecomposedTarget target;
    auto text = checkedText(t.at("text"), where + ".text", limits.max_text_bytes);
    if (!text) return text.status();
    target.text = std::move(*text);
    const json& kind = t.at("kind");
    if (!kind.is_string()) return reject(where + ".kind is not a string");
    if (kind == "explicit") {
      target.kind = TargetKind::kExplicit;
    } else if (kind == "inferred") {
      target.kind = TargetKind::kInferred;
    } else if (kind == "implied") {
      target.kind = TargetKind::kImplied;
    } else {
      return reject(where + ".kind is not explicit, inferred or implied");
    }
    const json& is_primary = t.at("primary");
    if (!is_primary.is_boolean()) return reject(where + ".primary is not a boolean");
    target.is_primary = is_primary.get<bool>();
    const json& relation = t.at("relation");
    if (!relation.is_string()) return reject(where + ".relation is not a string");
    target.relation = relation.get<std::string>();
    if (target.is_primary) {
      ++primaries;
      if (!target.relation.empty()) return reject(where + " is primary but has a relation");
      if (target.text != *primary) {
        return reject(where + " is primary but its text differs from 'primary'");
      }
      target.proximity = true;
    } else {
      if (target.relation.empty()) return reject(where + " has no relation to the primary");
      if (codePoints(target.relation) > limits.max_text_bytes)
        return reject(where + ".relation is too long");
      const auto prox = lex.relationProximity(target.relation);
      if (!prox)
        return reject(where + ".relation '" + target.relation + "' is not a known relation");
      target.proximity = *prox;
    }
    std::string missing;
    if (target.kind == TargetKind::kExplicit &&
        !wordsInInstruction(target.text, instruction_words, lex, missing)) {
      return reject(where + " is explicit but '" + missing + "' is not in the instruction");
    }
    // Implied objects answer a demand (paper III-C: "the room is on fire!"); for any other
    // instruction an implied extra target is the model adding a search of its own.
    if (target.kind == TargetKind::kImplied && !target.is_primary &&
        !wordsInInstruction(target.text, instruction_words, lex, missing) &&
        !rules_decomposer.looksLikeDemand(sanitised_instruction)) {
      return reject(where + " is implied but the instruction is not a demand");
    }
    d.targets.push_back(std::move(target));
  }
  if (primaries != 1) {
    return reject("exactly one target must be primary, found " + std::to_string(primaries));
  }
  // The primary first, as everywhere else.
  std::stable_partition(d.targets.begin(), d.targets.end(),
                        [](const DecomposedTarget& t) { return t.is_primary; });
  d.primary = *primary;
  const DecomposedTarget& p = d.targets.front();
  std::string missing;
  if (!wordsInInstruction(p.text, instruction_words, lex, missing)) {
    const bool demand_ok =
        p.kind == TargetKind::kImplied && rules_decomposer.looksLikeDemand(sanitised_instruction);
    if (!demand_ok) {
      return reject("primary target '" + p.text + "': '" + missing +
                    "' is not in the instruction and the instruction is not a demand");
    }
  }
  // A target that the instruction keeps away ("not in the bathroom") must not come back as a
  // proximity target.
  if (rules != nullptr) {
    for (const DecomposedTarget& r : rules->targets) {
      if (r.proximity) continue;
      for (const DecomposedTarget& t : d.targets) {
        if (t.text == r.text && t.proximity) {
          return reject("'" + t.text + "' is related by '" +
                        (t.is_primary ? std::string("primary") : t.relation) +
                        "' but the instruction says '" + r.relation + "'");
        }
      }
    }
  }
  // Every constraint the instruction states (as the rules read it) is kept: validation checks
  // the reply's constraints, so a reply that drops "on the table" or "not in the kitchen" would
  // let any remote pass. A constraint counts as kept when a reply target has its head word
  // (plurals tolerated) with the same kind of relation (proximity or not).
  if (rules != nullptr) {
    for (const DecomposedTarget* c : statedConstraints(*rules)) {
      const std::vector<std::string> cw = tokenizeWords(c->text);
      if (cw.empty()) continue;
      const std::string head = singularGuess(cw.back());
      const bool kept = std::any_of(d.targets.begin(), d.targets.end(), [&](const auto& t) {
        if (t.proximity != c->proximity && !t.is_primary) return false;
        for (const std::string& w : tokenizeWords(t.text)) {
          if (w == head || singularGuess(w) == head) return true;
        }
        return false;
      });
      if (!kept) {
        return reject("the instruction's constraint '" + c->relation + " " + c->text +
                      "' is missing from the reply");
      }
    }
  }
  buildQuerySet(d, limits.max_targets);
  buildRelations(d, limits.max_targets);
  if (has_relations) {
    auto relations = parseReplyRelations(reply.at("relations"), d, lex, limits);
    if (!relations) return relations.status();
    d.relations = std::move(*relations);
  }
  return d;
}

LvlmDecomposer::LvlmDecomposer(std::unique_ptr<LvlmClient> client, RuleDecomposer fallback,
                               PromptSet prompts, ReplyLimits limits)
    : client_(std::move(client)),
      fallback_(std::move(fallback)),
      prompts_(std::move(prompts)),
      limits_(limits),
      schema_(prompts_.schema) {
  // Fill the relation enum and the bounds from the lexicon and the limits, so that a server that
  // enforces the schema (llama-server's grammar) can only produce what the parser accepts.
  json relations = json::array({""});
  for (const std::string& r : fallback_.lexicon().relationNames()) relations.push_back(r);
  // A schema file of another shape is sent as it is (the reply is checked strictly anyway);
  // nlohmann throws on operator[] through a non-object, hence the try.
  try {
    auto& items = schema_["properties"]["targets"];
    items["maxItems"] = limits_.max_targets;
    items["items"]["properties"]["relation"] = {{"type", "string"}, {"enum", relations}};
    items["items"]["properties"]["text"]["maxLength"] = limits_.max_text_bytes;
    schema_["properties"]["primary"]["maxLength"] = limits_.max_text_bytes;
    if (schema_["properties"].contains("relations")) {
      auto& rel = schema_["properties"]["relations"];
      rel["maxItems"] = limits_.max_targets;
      json stated = relations;
      stated.erase(stated.begin());  // a relation constraint always has a relation
      rel["items"]["properties"]["relation"] = {{"type", "string"}, {"enum", stated}};
      rel["items"]["properties"]["related"]["items"]["maxLength"] = limits_.max_text_bytes;
    }
  } catch (const json::exception& e) {
    spdlog::warn("decompose: schema file has an unexpected shape ({}); sent unchanged", e.what());
    schema_ = prompts_.schema;
  }
}

Expected<json> LvlmDecomposer::buildMessages(const std::string& sanitised_instruction) const {
  // The instruction is data: a JSON string literal (quotes, backslashes and non-ASCII escaped),
  // substituted in one pass so that its text can never be read as template or prompt syntax.
  const std::string instruction_json =
      json(sanitised_instruction).dump(-1, ' ', true, json::error_handler_t::replace);
  std::string relations;
  for (const std::string& r : fallback_.lexicon().relationNames()) {
    if (!relations.empty()) relations += ", ";
    relations += r;
  }
  const std::map<std::string, std::string> values = {
      {"instruction_json", instruction_json},
      {"relations", relations},
      {"max_targets", std::to_string(limits_.max_targets)}};
  auto system = prompts_.system.render(values);
  if (!system) return system.status();
  auto user = prompts_.user.render(values);
  if (!user) return user.status();
  return json::array(
      {{{"role", "system"}, {"content", *system}}, {{"role", "user"}, {"content", *user}}});
}

Expected<DecomposeReport> LvlmDecomposer::decomposeWithReport(std::string_view instruction) {
  auto sanitised = sanitizeInstruction(instruction, fallback_.config().sanitize);
  if (!sanitised) return sanitised.status();
  auto rules = fallback_.decomposeConst(*sanitised);

  std::string reason;
  auto messages = buildMessages(*sanitised);
  if (!messages) {
    reason = messages.status().toString();
  } else {
    LvlmCallStats stats;
    auto content = client_->complete(*messages, prompts_.schema_name, schema_, &stats);
    if (!content) {
      reason = content.status().toString();
    } else {
      auto parsed =
          parseDecompositionReply(*content, *sanitised, fallback_, rules ? &rules.value() : nullptr,
                                  limits_, client_->config().model);
      if (parsed) return DecomposeReport{std::move(*parsed), true, ""};
      reason = parsed.status().toString();
    }
  }
  if (!rules) {
    spdlog::warn("decompose: LVLM failed ({}) and the rule-based decomposer too ({})", reason,
                 rules.status().toString());
    return Status(rules.status().code(),
                  "LVLM failed (" + reason + ") and " + rules.status().message());
  }
  spdlog::warn("decompose: using the rule-based result; LVLM result not used: {}", reason);
  return DecomposeReport{std::move(*rules), false, reason};
}

Expected<Decomposition> LvlmDecomposer::decompose(std::string_view instruction) {
  auto report = decomposeWithReport(instruction);
  if (!report) return report.status();
  return std::move(report->decomposition);
}

}  // namespace divnav
