// Demand phrasings that are not in the simulator's templates nor in the lexicon's demand triggers
// (issue 17): the widened needs of deploy/language/lexicon.yaml answer them, and what the lexicon
// cannot answer is "not understood", never a primary made of leftover words.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "deploy_lexicon.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav {
namespace {

using test::decomposer;

struct DemandCase {
  std::string instruction;
  std::string primary;  ///< "" = not understood.
  std::vector<std::string> query_set;
};

// Written by hand: instruction -> the object that meets the need, and Q. As for a demand, a lone
// implied object gets its room from the lexicon's inferred_places (refrigerator -> kitchen).
const std::vector<DemandCase> kDemands = {
    {"my phone is dead, where can I charge it", "charger", {"charger"}},
    {"my laptop battery is almost empty", "charger", {"charger"}},
    {"I need to charge my tablet", "charger", {"charger"}},
    {"I'd like to read a bit before bed", "book", {"book"}},
    {"I want to finish my chapter tonight", "book", {"book"}},
    {"I want to cook some pasta", "stove", {"stove", "kitchen"}},
    {"I'd like to fry an egg", "stove", {"stove", "kitchen"}},
    {"I need to heat up my leftovers", "microwave", {"microwave", "kitchen"}},
    {"my shirt is all wrinkled", "iron", {"iron"}},
    {"I need to do the laundry", "washing machine", {"washing machine", "laundry room"}},
    {"my clothes are wet and need drying", "dryer", {"dryer", "laundry room"}},
    {"I want to listen to some music", "speaker", {"speaker"}},
    {"I have to wake up early tomorrow", "alarm clock", {"alarm clock", "bedroom"}},
    {"I want to see how I look", "mirror", {"mirror", "bathroom"}},
    {"I have a terrible headache", "first aid kit", {"first aid kit"}},
    {"I need a bandage for my finger", "first aid kit", {"first aid kit"}},
    {"I want to take a long bath", "bathtub", {"bathtub", "bathroom"}},
    {"I need to keep the milk cold", "refrigerator", {"refrigerator", "kitchen"}},
    {"I'm starving", "refrigerator", {"refrigerator", "kitchen"}},
    {"I need to print my boarding pass", "printer", {"printer", "office"}},
    {"I want to play a video game", "television", {"television", "living room"}},
    {"I'd like to watch a movie tonight", "television", {"television", "living room"}},
    {"my hair is a mess", "hairbrush", {"hairbrush"}},
    {"I need to cut this paper in half", "scissors", {"scissors"}},
    {"I want to bake a cake", "oven", {"oven", "kitchen"}},
    {"I'd like to toast some bread", "toaster", {"toaster", "kitchen"}},
    {"I need to boil water for pasta", "kettle", {"kettle", "kitchen"}},
    {"I have to wash the dishes", "dishwasher", {"dishwasher", "kitchen"}},
    {"I want to sweep the floor", "broom", {"broom"}},
    {"I need to hang my coat", "coat rack", {"coat rack"}},
    {"I want to write a letter to grandma", "pen", {"pen"}},
    {"I need to send an email to my boss", "laptop", {"laptop", "office"}},
    {"I'm feeling chilly", "blanket", {"blanket"}},
    {"I need to get some rest", "bed", {"bed", "bedroom"}},
    {"my feet hurt, I have been standing all day", "chair", {"chair"}},
    {"I want to relax for a while", "sofa", {"sofa", "living room"}},
    {"I need to make a phone call", "phone", {"phone"}},
    {"I need to clean up this spill", "paper towel", {"paper towel", "bathroom"}},
    {"I need to take out the trash", "trash can", {"trash can"}},
    {"the baby is crying", "teddy bear", {"teddy bear"}},
    {"my hands are sticky", "sink", {"sink", "bathroom"}},
    {"it's so stuffy, I need some air", "window", {"window"}},
    {"I wonder what time it is", "clock", {"clock"}},
    {"I need to pee", "toilet", {"toilet"}},
    {"I'm dehydrated", "water bottle", {"water bottle"}},
    // The wider needs still keep a place the instruction names.
    {"I want to cook something in the kitchen", "stove", {"stove", "kitchen"}},
    // Not in the lexicon: not understood (no primary, empty Q).
    {"I'm bored", "", {}},
    {"what should I do now", "", {}},
    {"I feel like doing something fun", "", {}},
    {"where did I leave it", "", {}},
    {"can you help me", "", {}},
    {"I'd like to learn the violin", "", {}},
};

TEST(DemandPhrasings, WidenedNeedsAnswerUnseenPhrasings) {
  const RuleDecomposer& rules = decomposer();
  int understood = 0;
  int not_understood = 0;
  for (const DemandCase& c : kDemands) {
    auto d = rules.decomposeConst(c.instruction);
    ASSERT_TRUE(d.hasValue()) << c.instruction << ": " << d.status().toString();
    EXPECT_EQ(d->primary, c.primary) << c.instruction;
    EXPECT_EQ(d->query_set, c.query_set) << c.instruction;
    if (c.primary.empty()) {
      ++not_understood;
      EXPECT_FALSE(d->understood) << c.instruction;
      EXPECT_FALSE(d->not_understood_reason.empty()) << c.instruction;
      EXPECT_TRUE(d->targets.empty()) << c.instruction;
    } else {
      ++understood;
      EXPECT_TRUE(d->understood) << c.instruction << ": " << d->not_understood_reason;
      ASSERT_FALSE(d->targets.empty()) << c.instruction;
      EXPECT_EQ(d->targets.front().kind, TargetKind::kImplied) << c.instruction;
      EXPECT_TRUE(d->targets.front().is_primary) << c.instruction;
    }
  }
  EXPECT_GE(understood, 40);
  EXPECT_GE(not_understood, 5);
}

// None of these phrasings is a demand trigger of the lexicon (they are not its templates): the
// answers above come from the needs, not from a copy of the test's sentences.
TEST(DemandPhrasings, NoneIsADemandTriggerOfTheLexicon) {
  const Lexicon& lex = decomposer().lexicon();
  for (const DemandCase& c : kDemands) {
    const std::vector<std::string> words = tokenizeWords(c.instruction);
    for (const DemandEntry& e : lex.demands()) {
      for (const Phrase& trigger : e.triggers) {
        EXPECT_NE(trigger, words) << c.instruction;
      }
    }
  }
}

TEST(DemandPhrasings, LeftoverWordsAreNeverThePrimary) {
  // The issue's two examples, before issue 17: primary "phone is dead where can i charge" and
  // "i'd like to read bit before bed".
  const RuleDecomposer& rules = decomposer();
  for (const char* s : {"my phone is dead, where can I charge it",
                        "I'd like to read a bit before bed", "I'm bored"}) {
    auto d = rules.decomposeConst(s);
    ASSERT_TRUE(d.hasValue());
    EXPECT_NE(d->primary, "phone is dead where can i charge");
    EXPECT_NE(d->primary, "i'd like to read bit before bed");
    for (const std::string& w : tokenizeWords(d->primary)) {
      EXPECT_FALSE(rules.lexicon().isClauseWord(w)) << s << " -> " << d->primary;
    }
  }
}

TEST(DemandPhrasings, NotUnderstoodSaysWhy) {
  auto d = decomposer().decomposeConst("I'm bored");
  ASSERT_TRUE(d.hasValue());
  EXPECT_FALSE(d->understood);
  EXPECT_NE(d->not_understood_reason.find("i'm bored"), std::string::npos)
      << d->not_understood_reason;
  EXPECT_NE(d->not_understood_reason.find("not an object"), std::string::npos)
      << d->not_understood_reason;
  EXPECT_TRUE(d->query_set.empty());
  EXPECT_TRUE(d->primary.empty());
  EXPECT_TRUE(d->relations.empty());
}

TEST(DemandPhrasings, NeedsAreOptionalAndMalformedOnesAreRejected) {
  const std::string base = R"(version: 1
relations: [{phrase: "on", proximity: true}]
negations: ["not"]
command_prefixes: ["find"]
determiners: ["the"]
fillers: ["is"]
attributes: ["red"]
places: ["kitchen"]
inferred_places: {cup: kitchen}
demands: []
demand_cues: []
)";
  EXPECT_TRUE(Lexicon::fromYamlString(base).hasValue());  // issue 17's keys are optional
  const std::vector<std::string> bad = {
      "needs: 3\n",
      "needs: [{word_sets: [], object: x}]\n",
      "needs: [{word_sets: [\"a b\"]}]\n",
      "needs: [{word_sets: [\"a b\"], object: x, extra: 1}]\n",
      "needs: [{word_sets: [\"*\"], object: x}]\n",
      "needs: [{word_sets: [\"!!\"], object: x}]\n",
      "clause_words: [\"two words\"]\n",
      "clause_words: 7\n",
  };
  for (const std::string& extra : bad) {
    auto lex = Lexicon::fromYamlString(base + extra);
    EXPECT_FALSE(lex.hasValue()) << extra;
    if (!lex.hasValue()) {
      EXPECT_EQ(lex.status().code(), ErrorCode::kParse) << extra;
    }
  }
  auto good = Lexicon::fromYamlString(
      base +
      "clause_words: [\"i\"]\nneeds: [{word_sets: [\"charg*\", \"phone dead\"], object: "
      "charger}]\n");
  ASSERT_TRUE(good.hasValue()) << good.status().toString();
  EXPECT_EQ(good->needs().size(), 1u);
  EXPECT_TRUE(good->isClauseWord("i"));
  RuleDecomposer rules(std::move(*good));
  auto d = rules.decomposeConst("i am charging");
  ASSERT_TRUE(d.hasValue());
  EXPECT_EQ(d->primary, "charger");
  auto n = rules.decomposeConst("i am here");
  ASSERT_TRUE(n.hasValue());
  EXPECT_FALSE(n->understood);
}

}  // namespace
}  // namespace divnav
