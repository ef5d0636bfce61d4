#include "divnav/language/lexicon.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <set>
#include <sstream>

namespace divnav {
namespace {

constexpr std::size_t kMaxLexiconBytes = 4 * 1024 * 1024;
constexpr std::size_t kMaxPhraseBytes = 128;

constexpr std::array<std::string_view, 11> kKeys = {
    "version",    "relations", "negations", "command_prefixes", "determiners", "fillers",
    "attributes", "places",    "demands",   "inferred_places",  "demand_cues"};
/// Keys added by issue 17; a lexicon without them behaves as before.
constexpr std::array<std::string_view, 2> kOptionalKeys = {"clause_words", "needs"};

bool isWordByte(unsigned char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '\'' ||
         c == '-' || c >= 0x80;
}

Status formatError(std::string_view origin, const std::string& what) {
  return Status(ErrorCode::kParse, "lexicon " + std::string(origin) + ": " + what);
}

/// A scalar string of at most kMaxPhraseBytes.
Expected<std::string> readPhraseText(const YAML::Node& node, std::string_view origin,
                                     const std::string& where) {
  if (!node.IsScalar()) return formatError(origin, where + " must be a string");
  std::string text = node.as<std::string>();
  if (text.size() > kMaxPhraseBytes) {
    return formatError(origin,
                       where + " is longer than " + std::to_string(kMaxPhraseBytes) + " bytes");
  }
  return text;
}

/// A scalar string that tokenises to at least one word.
Expected<Phrase> readPhrase(const YAML::Node& node, std::string_view origin,
                            const std::string& where) {
  auto read = readPhraseText(node, origin, where);
  if (!read) return read.status();
  const std::string& text = *read;
  Phrase words = tokenizeWords(text);
  if (words.empty()) return formatError(origin, where + " has no words: '" + text + "'");
  return words;
}

Expected<std::vector<Phrase>> readPhraseList(const YAML::Node& root, const char* key,
                                             std::string_view origin) {
  const YAML::Node node = root[key];
  if (!node.IsSequence()) return formatError(origin, std::string("'") + key + "' must be a list");
  std::vector<Phrase> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    auto phrase = readPhrase(node[i], origin, std::string(key) + "[" + std::to_string(i) + "]");
    if (!phrase) return phrase.status();
    out.push_back(std::move(*phrase));
  }
  return out;
}

Expected<std::vector<std::string>> readWordList(const YAML::Node& root, const char* key,
                                                std::string_view origin, bool single_word) {
  auto phrases = readPhraseList(root, key, origin);
  if (!phrases) return phrases.status();
  std::vector<std::string> out;
  for (std::size_t i = 0; i < phrases->size(); ++i) {
    const Phrase& p = (*phrases)[i];
    if (single_word && p.size() != 1) {
      return formatError(origin, std::string(key) + "[" + std::to_string(i) +
                                     "] must be a single word, got '" + joinWords(p, 0, p.size()) +
                                     "'");
    }
    out.push_back(joinWords(p, 0, p.size()));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// A need's word set: words separated by spaces, each one word (a trailing "*" = prefix).
Expected<std::vector<NeedWord>> readNeedWords(const YAML::Node& node, std::string_view origin,
                                              const std::string& where) {
  auto read = readPhraseText(node, origin, where);
  if (!read) return read.status();
  const std::string& text = *read;
  std::vector<NeedWord> out;
  std::istringstream in(text);
  for (std::string token; in >> token;) {
    NeedWord w;
    if (token.size() > 1 && token.back() == '*') {
      w.prefix = true;
      token.pop_back();
    }
    const std::vector<std::string> words = tokenizeWords(token);
    if (words.size() != 1 || words[0] != token) {
      return formatError(
          origin, where + ": '" + token + "' must be one lower-case word (a trailing * allowed)");
    }
    w.word = words[0];
    out.push_back(std::move(w));
  }
  if (out.empty()) return formatError(origin, where + " has no words: '" + text + "'");
  return out;
}

bool containsSorted(const std::vector<std::string>& sorted, std::string_view word) {
  return std::binary_search(sorted.begin(), sorted.end(), word, std::less<>());
}

bool startsWithNegation(const Phrase& words, const std::vector<Phrase>& negations,
                        std::size_t& negation_len) {
  for (const Phrase& neg : negations) {
    if (neg.size() < words.size() && std::equal(neg.begin(), neg.end(), words.begin())) {
      negation_len = neg.size();
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<std::string> tokenizeWords(std::string_view text) {
  std::vector<std::string> words;
  std::string current;
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (isWordByte(c)) {
      current.push_back((c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : ch);
    } else if (!current.empty()) {
      words.push_back(std::move(current));
      current.clear();
    }
  }
  if (!current.empty()) words.push_back(std::move(current));
  // Apostrophes and hyphens only join letters: trim them at word edges ("'towel'" -> "towel").
  std::vector<std::string> out;
  out.reserve(words.size());
  for (std::string& w : words) {
    std::size_t b = 0;
    std::size_t e = w.size();
    while (b < e && (w[b] == '\'' || w[b] == '-')) ++b;
    while (e > b && (w[e - 1] == '-' ||
                     (w[e - 1] == '\'' && !(e >= 3 && w.compare(e - 3, 3, "n't") == 0)))) {
      --e;
    }
    if (e > b) out.push_back(w.substr(b, e - b));
  }
  return out;
}

std::string singularGuess(std::string_view word) {
  std::string w(word);
  if (w.size() > 4 && w.ends_with("ies")) return w.substr(0, w.size() - 3) + "y";
  if (w.size() > 3 &&
      (w.ends_with("ches") || w.ends_with("shes") || w.ends_with("xes") || w.ends_with("sses"))) {
    return w.substr(0, w.size() - 2);
  }
  if (w.size() > 3 && w.ends_with('s') && !w.ends_with("ss") && !w.ends_with("us") &&
      !w.ends_with("is")) {
    return w.substr(0, w.size() - 1);
  }
  return w;
}

std::string joinWords(const std::vector<std::string>& words, std::size_t begin, std::size_t end) {
  std::string out;
  for (std::size_t i = begin; i < end && i < words.size(); ++i) {
    if (!out.empty()) out.push_back(' ');
    out += words[i];
  }
  return out;
}

namespace {

/// The list `key` of {LIST: [ITEM, ...], object: TEXT} entries (the demands, the needs), where
/// LIST is `list_key`, each ITEM is read by `read_item(node, origin, where)` into the entry's
/// `items` and the object phrase is joined into `object`.
template <class Entry, class Item>
Expected<std::vector<Entry>> readObjectEntries(
    const YAML::Node& root, const std::string& key, const std::string& list_key,
    std::vector<Item> Entry::*items,
    Expected<Item> (*read_item)(const YAML::Node&, std::string_view, const std::string&),
    std::string_view origin) {
  const YAML::Node list = root[key];
  if (!list.IsSequence()) return formatError(origin, "'" + key + "' must be a list");
  std::vector<Entry> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = key + "[" + std::to_string(i) + "]";
    const YAML::Node node = list[i];
    if (!node.IsMap() || node.size() != 2 || !node[list_key] || !node["object"] ||
        !node[list_key].IsSequence() || node[list_key].size() == 0) {
      return formatError(origin, where + " must be {" + list_key + ": [TEXT, ...], object: TEXT}");
    }
    Entry entry;
    for (std::size_t k = 0; k < node[list_key].size(); ++k) {
      const std::string at = where + "." + list_key + "[" + std::to_string(k) + "]";
      auto item = read_item(node[list_key][k], origin, at);
      if (!item) return item.status();
      (entry.*items).push_back(std::move(*item));
    }
    auto object = readPhrase(node["object"], origin, where + ".object");
    if (!object) return object.status();
    entry.object = joinWords(*object, 0, object->size());
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace

Expected<Lexicon> Lexicon::loadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status(ErrorCode::kIo, "cannot open lexicon file '" + path +
                                      "' (pass --lexicon FILE or set DIVNAV_LANGUAGE_DIR)");
  }
  std::string text;
  char buffer[8192];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxLexiconBytes) {
      return Status(ErrorCode::kParse, "lexicon file '" + path + "' is larger than 4 MiB");
    }
  }
  return fromYamlString(text, path);
}

Expected<Lexicon> Lexicon::fromYamlString(std::string_view yaml, std::string_view origin) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    return formatError(origin, std::string("not valid YAML: ") + e.what());
  }
  try {
    if (!root.IsMap()) return formatError(origin, "the top level must be a mapping");
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end() &&
          std::find(kOptionalKeys.begin(), kOptionalKeys.end(), key) == kOptionalKeys.end()) {
        return formatError(origin, "unknown key '" + key + "'");
      }
    }
    for (std::string_view key : kKeys) {
      if (!root[std::string(key)]) {
        return formatError(origin, "missing key '" + std::string(key) + "'");
      }
    }
    const YAML::Node version = root["version"];
    if (!version.IsScalar() || version.as<std::string>() != "1") {
      return formatError(origin, "'version' must be 1");
    }

    Lexicon lex;
    const YAML::Node relations = root["relations"];
    if (!relations.IsSequence() || relations.size() == 0) {
      return formatError(origin, "'relations' must be a non-empty list");
    }
    std::set<Phrase> seen;
    for (std::size_t i = 0; i < relations.size(); ++i) {
      const std::string where = "relations[" + std::to_string(i) + "]";
      const YAML::Node r = relations[i];
      if (!r.IsMap() || r.size() != 2 || !r["phrase"] || !r["proximity"]) {
        return formatError(origin, where + " must be {phrase: TEXT, proximity: true|false}");
      }
      auto phrase = readPhrase(r["phrase"], origin, where + ".phrase");
      if (!phrase) return phrase.status();
      const std::string prox = r["proximity"].IsScalar() ? r["proximity"].as<std::string>() : "";
      if (prox != "true" && prox != "false") {
        return formatError(origin, where + ".proximity must be true or false");
      }
      if (!seen.insert(*phrase).second) {
        return formatError(origin,
                           where + " repeats '" + joinWords(*phrase, 0, phrase->size()) + "'");
      }
      lex.relations_.push_back({std::move(*phrase), prox == "true"});
    }
    // Longest phrases first so that matching is greedy ("in front of" before "in").
    std::stable_sort(lex.relations_.begin(), lex.relations_.end(),
                     [](const RelationEntry& a, const RelationEntry& b) {
                       return a.phrase.size() > b.phrase.size();
                     });

    auto byLengthDesc = [](const Phrase& a, const Phrase& b) { return a.size() > b.size(); };
    auto negations = readPhraseList(root, "negations", origin);
    if (!negations) return negations.status();
    lex.negations_ = std::move(*negations);
    std::stable_sort(lex.negations_.begin(), lex.negations_.end(), byLengthDesc);
    auto prefixes = readPhraseList(root, "command_prefixes", origin);
    if (!prefixes) return prefixes.status();
    lex.command_prefixes_ = std::move(*prefixes);
    std::stable_sort(lex.command_prefixes_.begin(), lex.command_prefixes_.end(), byLengthDesc);
    auto cues = readPhraseList(root, "demand_cues", origin);
    if (!cues) return cues.status();
    lex.demand_cues_ = std::move(*cues);

    // readWordList(root, key, origin, single_word) into `to`.
    const auto readWords = [&](const char* key, bool single_word,
                               std::vector<std::string>& to) -> Status {
      auto words = readWordList(root, key, origin, single_word);
      if (!words) return words.status();
      to = std::move(*words);
      return {};
    };
    if (Status s = readWords("determiners", true, lex.determiners_); !s) return s;
    if (Status s = readWords("fillers", true, lex.fillers_); !s) return s;
    if (Status s = readWords("attributes", true, lex.attributes_); !s) return s;
    if (Status s = readWords("places", false, lex.places_); !s) return s;

    const YAML::Node inferred = root["inferred_places"];
    if (!inferred.IsMap()) {
      return formatError(origin, "'inferred_places' must be a mapping OBJECT: PLACE");
    }
    for (const auto& kv : inferred) {
      auto object = readPhrase(kv.first, origin, "an inferred_places key");
      if (!object) return object.status();
      const std::string key = joinWords(*object, 0, object->size());
      auto place = readPhrase(kv.second, origin, "inferred_places['" + key + "']");
      if (!place) return place.status();
      lex.inferred_places_[key] = joinWords(*place, 0, place->size());
    }

    auto demands =
        readObjectEntries(root, "demands", "triggers", &DemandEntry::triggers, readPhrase, origin);
    if (!demands) return demands.status();
    lex.demands_ = std::move(*demands);

    if (root["clause_words"]) {
      if (Status s = readWords("clause_words", true, lex.clause_words_); !s) return s;
    }
    if (root["needs"]) {
      auto needs = readObjectEntries(root, "needs", "word_sets", &NeedEntry::word_sets,
                                     readNeedWords, origin);
      if (!needs) return needs.status();
      lex.needs_ = std::move(*needs);
    }
    return lex;
  } catch (const YAML::Exception& e) {
    return formatError(origin, std::string("unexpected structure: ") + e.what());
  }
}

bool Lexicon::isDeterminer(std::string_view word) const {
  return containsSorted(determiners_, word);
}
bool Lexicon::isFiller(std::string_view word) const { return containsSorted(fillers_, word); }
bool Lexicon::isAttribute(std::string_view word) const { return containsSorted(attributes_, word); }
bool Lexicon::isClauseWord(std::string_view word) const {
  return containsSorted(clause_words_, word);
}

const NeedEntry* Lexicon::findNeed(const std::vector<std::string>& words) const {
  const auto occurs = [&](const NeedWord& n) {
    return std::any_of(words.begin(), words.end(), [&](const std::string& w) {
      if (n.prefix) return w.size() >= n.word.size() && w.compare(0, n.word.size(), n.word) == 0;
      return w == n.word || singularGuess(w) == n.word;
    });
  };
  const NeedEntry* best = nullptr;
  std::size_t best_size = 0;
  for (const NeedEntry& e : needs_) {
    for (const std::vector<NeedWord>& set : e.word_sets) {
      if (set.size() > best_size && std::all_of(set.begin(), set.end(), occurs)) {
        best = &e;
        best_size = set.size();
      }
    }
  }
  return best;
}

bool Lexicon::isPlace(std::string_view text) const {
  if (containsSorted(places_, text)) return true;
  const std::vector<std::string> words = tokenizeWords(text);
  if (words.empty()) return false;
  std::vector<std::string> singular = words;
  singular.back() = singularGuess(words.back());
  return containsSorted(places_, joinWords(singular, 0, singular.size()));
}

std::optional<bool> Lexicon::relationProximity(std::string_view relation) const {
  Phrase words = tokenizeWords(relation);
  if (words.empty()) return std::nullopt;
  for (const RelationEntry& r : relations_) {
    if (r.phrase == words) return r.proximity;
  }
  std::size_t neg_len = 0;
  if (startsWithNegation(words, negations_, neg_len)) {
    Phrase rest(words.begin() + static_cast<std::ptrdiff_t>(neg_len), words.end());
    for (const RelationEntry& r : relations_) {
      if (r.phrase == rest) return !r.proximity;
    }
  }
  return std::nullopt;
}

std::string Lexicon::inferredPlace(std::string_view object) const {
  const std::vector<std::string> words = tokenizeWords(object);
  if (words.empty()) return {};
  std::vector<std::string> candidates;
  candidates.push_back(joinWords(words, 0, words.size()));
  std::vector<std::string> singular = words;
  singular.back() = singularGuess(words.back());
  candidates.push_back(joinWords(singular, 0, singular.size()));
  if (words.size() > 1) {
    candidates.push_back(words.back());
    candidates.push_back(singular.back());
  }
  for (const std::string& c : candidates) {
    auto it = inferred_places_.find(c);
    if (it != inferred_places_.end()) return it->second;
  }
  return {};
}

std::vector<std::string> Lexicon::relationNames() const {
  std::vector<std::string> out;
  for (const RelationEntry& r : relations_) out.push_back(joinWords(r.phrase, 0, r.phrase.size()));
  return out;
}

}  // namespace divnav
