// Query scopes and stated constraints of a decomposition (issue 10: the OneMap baseline queries
// the primary alone; validation checks what the instruction states, never an inferred place).
#include "divnav/language/decomposition.hpp"

#include <gtest/gtest.h>

#include <string>

#include "divnav/language/rule_decomposer.hpp"

namespace divnav {
namespace {

const std::string kLexiconPath = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";

Decomposition decompose(const std::string& instruction) {
  auto lex = Lexicon::loadFile(kLexiconPath);
  EXPECT_TRUE(lex.hasValue()) << lex.status().toString();
  RuleDecomposer rules(std::move(lex.value()));
  auto d = rules.decompose(instruction);
  EXPECT_TRUE(d.hasValue()) << d.status().toString();
  return d ? *d : Decomposition{};
}

std::vector<std::string> constraintTexts(const Decomposition& d) {
  std::vector<std::string> out;
  for (const DecomposedTarget* t : statedConstraints(d)) out.push_back(t->relation + " " + t->text);
  return out;
}

TEST(Decomposition, StatedConstraintsLeaveOutInferredPlaces) {
  const Decomposition cup = decompose("find the cup");
  ASSERT_EQ(cup.query_set, (std::vector<std::string>{"cup", "kitchen"}));  // inferred: steers
  EXPECT_TRUE(constraintTexts(cup).empty());
  EXPECT_EQ(constraintTexts(decompose("the cup in the kitchen")),
            (std::vector<std::string>{"in kitchen"}));
  EXPECT_EQ(constraintTexts(decompose("the chair not in the kitchen")),
            (std::vector<std::string>{"not in kitchen"}));  // non-proximity: validated, not queried
  EXPECT_EQ(constraintTexts(decompose("the cup on the table in the kitchen")),
            (std::vector<std::string>{"on table", "in kitchen"}));
  // A demand: the implied object is the primary; the need is not a constraint.
  const Decomposition need = decompose("I need to dry my hands");
  EXPECT_EQ(need.primary, "towel");
  EXPECT_TRUE(constraintTexts(need).empty());
}

TEST(Decomposition, QueryScopes) {
  Decomposition d = decompose("find the cup");
  Decomposition all = d;
  applyQueryScope(all, QueryScope::kAll);
  EXPECT_EQ(all.query_set, d.query_set);
  Decomposition primary = d;
  applyQueryScope(primary, QueryScope::kPrimary);
  EXPECT_EQ(primary.query_set, (std::vector<std::string>{"cup"}));
  ASSERT_FALSE(primary.dropped.empty());
  EXPECT_EQ(primary.dropped.back().text, "kitchen");
  EXPECT_EQ(primary.targets.size(), d.targets.size());  // the decomposition itself is kept
  Decomposition stated = d;
  applyQueryScope(stated, QueryScope::kStated);
  EXPECT_EQ(stated.query_set, (std::vector<std::string>{"cup"}));

  Decomposition rel = decompose("the remote on the table");
  Decomposition rel_stated = rel;
  applyQueryScope(rel_stated, QueryScope::kStated);
  EXPECT_EQ(rel_stated.query_set, (std::vector<std::string>{"remote", "table"}));
  applyQueryScope(rel, QueryScope::kPrimary);
  EXPECT_EQ(rel.query_set, (std::vector<std::string>{"remote"}));
}

TEST(Decomposition, QueryScopeNames) {
  for (const QueryScope s : {QueryScope::kAll, QueryScope::kStated, QueryScope::kPrimary}) {
    EXPECT_EQ(queryScopeFromName(queryScopeName(s)), s);
  }
  EXPECT_FALSE(queryScopeFromName("everything").has_value());
}

}  // namespace
}  // namespace divnav
