#pragma once
// The deployed lexicon (deploy/language/lexicon.yaml) and a rule decomposer over it, loaded once
// per test binary: the tests of what the shipped lexicon answers.

#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "divnav/language/lexicon.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav::test {

inline const std::string kLexiconPath =
    std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";

inline const RuleDecomposer& decomposer() {
  static const RuleDecomposer d = [] {
    auto lex = Lexicon::loadFile(kLexiconPath);
    EXPECT_TRUE(lex.hasValue()) << lex.status().toString();
    return RuleDecomposer(std::move(lex.value()));
  }();
  return d;
}

}  // namespace divnav::test
