// Lexicon loading: the shipped file, user extensions, and every kind of malformed file.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "divnav/language/instruction_sanitizer.hpp"
#include "divnav/language/lexicon.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav {
namespace {

const std::string kLexiconPath = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";

const char* kMinimal = R"(version: 1
relations:
  - {phrase: "on", proximity: true}
  - {phrase: "far from", proximity: false}
negations: ["not"]
command_prefixes: ["find"]
determiners: ["the", "a"]
fillers: ["is"]
attributes: ["blue"]
places: ["kitchen"]
inferred_places: {kettle: kitchen}
demands:
  - {triggers: ["want tea"], object: "teapot"}
demand_cues: ["i want"]
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Lexicon, ShippedFileLoads) {
  auto lex = Lexicon::loadFile(kLexiconPath);
  ASSERT_TRUE(lex.hasValue()) << lex.status().toString();
  EXPECT_GE(lex->relations().size(), 20u);
  EXPECT_EQ(lex->inferredPlace("towel"), "bathroom");
  EXPECT_EQ(lex->inferredPlace("towels"), "bathroom");
  EXPECT_EQ(lex->inferredPlace("white towel"), "bathroom");
  EXPECT_EQ(lex->inferredPlace("unicorn"), "");
  EXPECT_TRUE(lex->isPlace("living room"));
  EXPECT_TRUE(lex->isPlace("kitchens"));
  EXPECT_FALSE(lex->isPlace("table"));
  EXPECT_EQ(lex->relationProximity("next to"), std::optional<bool>(true));
  EXPECT_EQ(lex->relationProximity("not in"), std::optional<bool>(false));
  EXPECT_EQ(lex->relationProximity("not near"), std::optional<bool>(false));
  EXPECT_EQ(lex->relationProximity("not far from"), std::optional<bool>(true));
  EXPECT_EQ(lex->relationProximity("orbiting"), std::nullopt);
  EXPECT_EQ(lex->relationProximity(""), std::nullopt);
}

TEST(Lexicon, UserExtensionChangesTheDecomposition) {
  auto lex = Lexicon::fromYamlString(kMinimal);
  ASSERT_TRUE(lex.hasValue()) << lex.status().toString();
  RuleDecomposer decomposer(std::move(*lex));
  auto kettle = decomposer.decompose("find the kettle");
  ASSERT_TRUE(kettle.hasValue());
  EXPECT_EQ(kettle->query_set, (std::vector<std::string>{"kettle", "kitchen"}));
  auto tea = decomposer.decompose("I want tea");
  ASSERT_TRUE(tea.hasValue());
  EXPECT_EQ(tea->primary, "teapot");
  auto far = decomposer.decompose("the blue cup far from the sink");
  ASSERT_TRUE(far.hasValue());
  EXPECT_EQ(far->query_set, std::vector<std::string>{"blue cup"});
  // "near" is not in this lexicon: it stays part of the phrase.
  auto near = decomposer.decompose("the cup near the sink");
  ASSERT_TRUE(near.hasValue());
  EXPECT_EQ(near->primary, "cup near sink");
}

TEST(Lexicon, MalformedFilesGiveClearErrors) {
  const std::string base = kMinimal;
  struct Bad {
    std::string yaml;
    std::string message_part;
  };
  const std::vector<Bad> cases = {
      {"version: [1", "not valid YAML"},
      {"- just a list", "top level must be a mapping"},
      {"", "top level must be a mapping"},
      {replaced(base, "version: 1", "version: 2"), "'version' must be 1"},
      {base + "colours: [red]\n", "unknown key 'colours'"},
      {replaced(base, "demand_cues: [\"i want\"]\n", ""), "missing key 'demand_cues'"},
      {replaced(base, "proximity: true}", "proximity: maybe}"), "proximity must be true or false"},
      {replaced(base, "{phrase: \"on\", proximity: true}", "{phrase: \"on\"}"),
       "must be {phrase: TEXT, proximity: true|false}"},
      {replaced(base, "{phrase: \"on\", proximity: true}", "{phrase: \"!!\", proximity: true}"),
       "has no words"},
      {replaced(base, "{phrase: \"far from\", proximity: false}",
                "{phrase: \"ON\", proximity: false}"),
       "repeats 'on'"},
      {replaced(base, "negations: [\"not\"]", "negations: not"), "'negations' must be a list"},
      {replaced(base, "determiners: [\"the\", \"a\"]", "determiners: [\"the\", [\"a\"]]"),
       "determiners[1] must be a string"},
      {replaced(base, "attributes: [\"blue\"]", "attributes: [\"dark blue\"]"),
       "must be a single word"},
      {replaced(base, "inferred_places: {kettle: kitchen}", "inferred_places: [kettle]"),
       "'inferred_places' must be a mapping"},
      {replaced(base, "{triggers: [\"want tea\"], object: \"teapot\"}",
                "{triggers: [], object: x}"),
       "must be {triggers: [TEXT, ...], object: TEXT}"},
      {replaced(base,
                "relations:\n  - {phrase: \"on\", proximity: true}\n  - {phrase: \"far from\", "
                "proximity: false}",
                "relations: []"),
       "'relations' must be a non-empty list"},
  };
  for (const Bad& b : cases) {
    auto lex = Lexicon::fromYamlString(b.yaml, "test.yaml");
    ASSERT_FALSE(lex.hasValue()) << b.yaml;
    EXPECT_EQ(lex.status().code(), ErrorCode::kParse) << b.yaml;
    EXPECT_NE(lex.status().message().find(b.message_part), std::string::npos)
        << lex.status().message() << " should contain " << b.message_part;
    EXPECT_NE(lex.status().message().find("test.yaml"), std::string::npos);
  }
}

TEST(Lexicon, MissingFileIsAnIoError) {
  auto lex = Lexicon::loadFile("/nonexistent/lexicon.yaml");
  ASSERT_FALSE(lex.hasValue());
  EXPECT_EQ(lex.status().code(), ErrorCode::kIo);
}

TEST(Lexicon, FileWithBinaryGarbage) {
  const std::string path = testing::TempDir() + "/divnav_bad_lexicon.yaml";
  {
    std::ofstream out(path, std::ios::binary);
    out << std::string("\xff\xfe\x00\x01{{{", 7);
  }
  auto lex = Lexicon::loadFile(path);
  EXPECT_FALSE(lex.hasValue());
  std::remove(path.c_str());
}

TEST(Tokenizer, WordsAndEdges) {
  EXPECT_EQ(tokenizeWords("The blue-ish rug!"),
            (std::vector<std::string>{"the", "blue-ish", "rug"}));
  EXPECT_EQ(tokenizeWords("'towel' isn't here"),
            (std::vector<std::string>{"towel", "isn't", "here"}));
  EXPECT_EQ(tokenizeWords("Café über"), (std::vector<std::string>{"café", "über"}));
  EXPECT_TRUE(tokenizeWords("?! -- ''").empty());
  EXPECT_EQ(singularGuess("towels"), "towel");
  EXPECT_EQ(singularGuess("boxes"), "box");
  EXPECT_EQ(singularGuess("glass"), "glass");
  EXPECT_EQ(singularGuess("batteries"), "battery");
}

TEST(Sanitizer, StripsAndCollapses) {
  auto s = sanitizeInstruction("  find\t\tthe \x1b cup\r\n\x7f ");
  ASSERT_TRUE(s.hasValue());
  EXPECT_EQ(*s, "find the cup");
  // Bidi override and zero-width space are removed; other non-ASCII text is kept.
  auto b = sanitizeInstruction(
      "caf\xc3\xa9 \xe2\x80\xae"
      "cup\xe2\x80\x8b");
  ASSERT_TRUE(b.hasValue());
  EXPECT_EQ(*b, "caf\xc3\xa9 cup");
}

TEST(Sanitizer, RejectsBadInput) {
  for (const std::string& bad :
       {std::string("\xff"), std::string("cup \xc0\xaf"), std::string("\xed\xa0\x80"),
        std::string("\xe2\x80"), std::string(""), std::string("\x01\x02"),
        std::string(1025, 'x')}) {
    auto s = sanitizeInstruction(bad);
    EXPECT_FALSE(s.hasValue());
    EXPECT_EQ(s.status().code(), ErrorCode::kInvalidArgument);
  }
  EXPECT_TRUE(sanitizeInstruction(std::string(1024, 'x')).hasValue());
  SanitizeConfig small;
  small.max_instruction_bytes = 4;
  EXPECT_FALSE(sanitizeInstruction("towel", small).hasValue());
  EXPECT_TRUE(sanitizeInstruction("cup", small).hasValue());
}

}  // namespace
}  // namespace divnav
