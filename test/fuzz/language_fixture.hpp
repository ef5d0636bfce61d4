#pragma once
// The deployed lexicon (deploy/language/lexicon.yaml) and a rule decomposer over it, loaded once
// per fuzz process.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "divnav/language/lexicon.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav::fuzz {

inline const RuleDecomposer& deployedRules() {
  static const RuleDecomposer rules = [] {
    const std::string path = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";
    auto lexicon = Lexicon::loadFile(path);
    if (!lexicon) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), lexicon.status().toString().c_str());
      std::abort();
    }
    return RuleDecomposer(std::move(*lexicon));
  }();
  return rules;
}

}  // namespace divnav::fuzz
