// The rule-based decomposer on a table of instructions of every kind (issue 5 acceptance).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "divnav/language/decomposition_json.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav {
namespace {

const std::string kLexiconPath = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";

RuleDecomposer makeDecomposer() {
  auto lex = Lexicon::loadFile(kLexiconPath);
  EXPECT_TRUE(lex.hasValue()) << lex.status().toString();
  return RuleDecomposer(std::move(lex.value()));
}

struct Case {
  const char* kind;  ///< For the failure message only.
  std::string instruction;
  std::string primary;
  std::vector<std::string> query_set;
  std::vector<std::string> dropped;
};

// instruction -> primary target, query set Q (primary first), dropped targets.
const std::vector<Case> kCases = {
    // simple
    {"simple", "a towel", "towel", {"towel", "bathroom"}, {}},
    {"simple", "find the television", "television", {"television", "living room"}, {}},
    {"simple", "chair", "chair", {"chair"}, {}},
    {"simple", "Find a plant", "plant", {"plant"}, {}},
    {"simple", "go to the bed", "bed", {"bed", "bedroom"}, {}},
    {"simple", "Please find me the microwave.", "microwave", {"microwave", "kitchen"}, {}},
    {"simple", "where is the laptop?", "laptop", {"laptop", "office"}, {}},
    {"simple", "look for towels", "towels", {"towels", "bathroom"}, {}},
    {"simple", "navigate to the kitchen", "kitchen", {"kitchen"}, {}},
    {"simple", "can you find the toilet paper", "toilet paper", {"toilet paper", "bathroom"}, {}},
    {"simple", "SOFA", "sofa", {"sofa", "living room"}, {}},
    {"simple", "search for a mug", "mug", {"mug", "kitchen"}, {}},
    // attribute
    {"attribute", "the blue rug", "blue rug", {"blue rug"}, {}},
    {"attribute", "find the red chair", "red chair", {"red chair"}, {}},
    {"attribute", "a small wooden box", "small wooden box", {"small wooden box"}, {}},
    {"attribute",
     "the black leather sofa",
     "black leather sofa",
     {"black leather sofa", "living room"},
     {}},
    {"attribute", "the white towel", "white towel", {"white towel", "bathroom"}, {}},
    {"attribute", "the blue rug inside the bathroom", "blue rug", {"blue rug", "bathroom"}, {}},
    {"attribute", "the blue rug in the bathroom", "blue rug", {"blue rug", "bathroom"}, {}},
    {"attribute",
     "the big green potted plant near the window",
     "big green potted plant",
     {"big green potted plant", "window"},
     {}},
    // proximity relations
    {"proximity", "find the remote on the table", "remote", {"remote", "table"}, {}},
    {"proximity", "the cup on top of the fridge", "cup", {"cup", "fridge"}, {}},
    {"proximity", "the book under the bed", "book", {"book", "bed"}, {}},
    {"proximity", "the lamp next to the sofa", "lamp", {"lamp", "sofa"}, {}},
    {"proximity", "the shoes by the door", "shoes", {"shoes", "door"}, {}},
    {"proximity", "the chair beside the desk", "chair", {"chair", "desk"}, {}},
    {"proximity", "the person at the counter", "person", {"person", "counter"}, {}},
    {"proximity", "the bag behind the couch", "bag", {"bag", "couch"}, {}},
    {"proximity", "the plant in front of the window", "plant", {"plant", "window"}, {}},
    {"proximity", "the keys inside the drawer", "keys", {"keys", "drawer"}, {}},
    {"proximity",
     "the picture on the wall in the hallway",
     "picture",
     {"picture", "wall", "hallway"},
     {}},
    {"proximity", "the cup that is on the table", "cup", {"cup", "table"}, {}},
    {"proximity", "the vase between the lamp and the clock", "vase", {"vase", "lamp", "clock"}, {}},
    {"proximity", "the painting above the fireplace", "painting", {"painting", "fireplace"}, {}},
    {"proximity", "the cat near the radiator", "cat", {"cat", "radiator"}, {}},
    {"proximity", "the bottle to the left of the sink", "bottle", {"bottle", "sink"}, {}},
    {"proximity", "a mug close to the kettle", "mug", {"mug", "kettle"}, {}},
    {"proximity", "the chair not far from the table", "chair", {"chair", "table"}, {}},
    {"proximity",
     "Find me the birthday robot with his Christmas tree",
     "birthday robot",
     {"birthday robot", "christmas tree"},
     {}},
    // non-proximity relations
    {"non-proximity", "the rug not in the bathroom", "rug", {"rug"}, {"bathroom"}},
    {"non-proximity", "the cup not on the table", "cup", {"cup"}, {"table"}},
    {"non-proximity", "the chair far from the window", "chair", {"chair"}, {"window"}},
    {"non-proximity", "the bike away from the garage", "bike", {"bike"}, {"garage"}},
    {"non-proximity", "the bench outside the house", "bench", {"bench"}, {"house"}},
    {"non-proximity", "a plate without food", "plate", {"plate"}, {"food"}},
    {"non-proximity", "the lamp that is not near the bed", "lamp", {"lamp"}, {"bed"}},
    {"non-proximity",
     "the towel in the kitchen, not in the bathroom",
     "towel",
     {"towel", "kitchen"},
     {"bathroom"}},
    {"non-proximity", "the box which isn't under the table", "box", {"box"}, {"table"}},
    {"non-proximity",
     "the red rug not in the bedroom but in the hallway",
     "red rug",
     {"red rug", "hallway"},
     {"bedroom"}},
    // demands
    {"demand", "the room is on fire!", "fire extinguisher", {"fire extinguisher"}, {}},
    {"demand", "I need to dry my hands", "towel", {"towel", "bathroom"}, {}},
    {"demand", "I'm thirsty", "water bottle", {"water bottle"}, {}},
    {"demand", "I am so tired", "bed", {"bed", "bedroom"}, {}},
    {"demand", "I need to wash my hands", "sink", {"sink", "bathroom"}, {}},
    {"demand", "help, the kitchen is on fire", "fire extinguisher", {"fire extinguisher"}, {}},
    {"demand", "I need to dry my hands, the one in the kitchen", "towel", {"towel", "kitchen"}, {}},
    {"demand", "I'm hungry, look in the kitchen", "refrigerator", {"refrigerator", "kitchen"}, {}},
    {"demand", "I want to brush my teeth", "toothbrush", {"toothbrush", "bathroom"}, {}},
    {"demand", "I cut myself", "first aid kit", {"first aid kit"}, {}},
    // fine-grained names pass through
    {"fine-grained", "the Eames lounge chair", "eames lounge chair", {"eames lounge chair"}, {}},
    {"fine-grained",
     "find the R2-D2 figurine on the shelf",
     "r2-d2 figurine",
     {"r2-d2 figurine", "shelf"},
     {}},
    {"fine-grained", "the Mona Lisa poster", "mona lisa poster", {"mona lisa poster"}, {}},
    {"fine-grained",
     "the dog's bowl next to the fridge",
     "dog's bowl",
     {"dog's bowl", "fridge"},
     {}},
    {"fine-grained",
     "the Nespresso machine on the counter",
     "nespresso machine",
     {"nespresso machine", "counter"},
     {}},
    {"fine-grained",
     "the stuffed teddy bear in the nursery",
     "stuffed teddy bear",
     {"stuffed teddy bear", "nursery"},
     {}},
    // unusual spacing, case and punctuation
    {"format", "  FIND   the\tRemote\non the TABLE  ", "remote", {"remote", "table"}, {}},
    {"format", "the \"blue\" rug!!!", "blue rug", {"blue rug"}, {}},
    {"format", "next to the sofa", "sofa", {"sofa", "living room"}, {}},
    {"format", "the cup on the cup", "cup", {"cup"}, {"cup"}},
};

std::vector<std::string> droppedTexts(const Decomposition& d) {
  std::vector<std::string> out;
  for (const DroppedTarget& t : d.dropped) out.push_back(t.text);
  return out;
}

TEST(RuleDecomposer, TableHasEnoughCasesOfEveryKind) {
  EXPECT_GE(kCases.size(), 60u);
  for (const char* kind :
       {"simple", "attribute", "proximity", "non-proximity", "demand", "fine-grained"}) {
    std::size_t n = 0;
    for (const Case& c : kCases) n += std::string(c.kind) == kind ? 1 : 0;
    EXPECT_GE(n, 5u) << kind;
  }
}

TEST(RuleDecomposer, Table) {
  RuleDecomposer decomposer = makeDecomposer();
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.kind) + ": '" + c.instruction + "'");
    auto d = decomposer.decompose(c.instruction);
    ASSERT_TRUE(d.hasValue()) << d.status().toString();
    EXPECT_EQ(d->primary, c.primary);
    EXPECT_EQ(d->query_set, c.query_set);
    EXPECT_EQ(droppedTexts(*d), c.dropped);
    EXPECT_EQ(d->source, "rules");
    // Invariants: exactly one primary target, first in Q, and every target either in Q or dropped.
    int primaries = 0;
    for (const DecomposedTarget& t : d->targets) primaries += t.is_primary ? 1 : 0;
    EXPECT_EQ(primaries, 1);
    ASSERT_FALSE(d->query_set.empty());
    EXPECT_EQ(d->query_set.front(), d->primary);
    for (const DecomposedTarget& t : d->targets) {
      const bool in_q =
          std::find(d->query_set.begin(), d->query_set.end(), t.text) != d->query_set.end();
      const std::vector<std::string> dropped_texts = droppedTexts(*d);
      const bool dropped =
          std::find(dropped_texts.begin(), dropped_texts.end(), t.text) != dropped_texts.end();
      EXPECT_TRUE(in_q || dropped) << t.text;
    }
    // JSON round trip keeps everything.
    auto back = decompositionFromJsonString(decompositionToJsonString(*d));
    ASSERT_TRUE(back.hasValue()) << back.status().toString();
    EXPECT_EQ(decompositionToJsonString(*back), decompositionToJsonString(*d));
  }
}

TEST(RuleDecomposer, PaperRugExampleHasRelationAndAttribute) {
  RuleDecomposer decomposer = makeDecomposer();
  auto d = decomposer.decompose("the blue rug in the bathroom");
  ASSERT_TRUE(d.hasValue());
  ASSERT_EQ(d->targets.size(), 2u);
  EXPECT_TRUE(d->targets[0].is_primary);
  EXPECT_EQ(d->targets[0].attributes, std::vector<std::string>{"blue"});
  EXPECT_EQ(d->targets[1].text, "bathroom");
  EXPECT_EQ(d->targets[1].relation, "in");
  EXPECT_TRUE(d->targets[1].proximity);
  EXPECT_EQ(d->targets[1].kind, TargetKind::kExplicit);
}

TEST(RuleDecomposer, NegatedRelationIsNonProximityWithReason) {
  RuleDecomposer decomposer = makeDecomposer();
  auto d = decomposer.decompose("the rug not in the bathroom");
  ASSERT_TRUE(d.hasValue());
  ASSERT_EQ(d->targets.size(), 2u);
  EXPECT_EQ(d->targets[1].relation, "not in");
  EXPECT_FALSE(d->targets[1].proximity);
  ASSERT_EQ(d->dropped.size(), 1u);
  EXPECT_EQ(d->dropped[0].reason, "non-proximity relation 'not in'");
  auto d2 = decomposer.decompose("the lamp that is not near the bed");
  ASSERT_TRUE(d2.hasValue());
  EXPECT_EQ(d2->targets[1].relation, "not near");
}

TEST(RuleDecomposer, KindsOfTargets) {
  RuleDecomposer decomposer = makeDecomposer();
  auto fire = decomposer.decompose("the room is on fire!");
  ASSERT_TRUE(fire.hasValue());
  ASSERT_EQ(fire->targets.size(), 1u);
  EXPECT_EQ(fire->targets[0].kind, TargetKind::kImplied);
  auto towel = decomposer.decompose("a towel");
  ASSERT_TRUE(towel.hasValue());
  ASSERT_EQ(towel->targets.size(), 2u);
  EXPECT_EQ(towel->targets[0].kind, TargetKind::kExplicit);
  EXPECT_EQ(towel->targets[1].kind, TargetKind::kInferred);
  EXPECT_EQ(towel->targets[1].relation, "in");
}

TEST(RuleDecomposer, PlaceInferenceCanBeTurnedOff) {
  auto lex = Lexicon::loadFile(kLexiconPath);
  ASSERT_TRUE(lex.hasValue());
  RuleDecomposerConfig config;
  config.infer_places = false;
  RuleDecomposer decomposer(std::move(*lex), config);
  auto d = decomposer.decompose("a towel");
  ASSERT_TRUE(d.hasValue());
  EXPECT_EQ(d->query_set, std::vector<std::string>{"towel"});
}

TEST(RuleDecomposer, TooManyTargetsAreDropped) {
  auto lex = Lexicon::loadFile(kLexiconPath);
  ASSERT_TRUE(lex.hasValue());
  RuleDecomposerConfig config;
  config.max_targets = 2;
  RuleDecomposer decomposer(std::move(*lex), config);
  auto d = decomposer.decompose("the picture on the wall in the hallway");
  ASSERT_TRUE(d.hasValue());
  EXPECT_EQ(d->query_set, (std::vector<std::string>{"picture", "wall"}));
  ASSERT_EQ(d->dropped.size(), 1u);
  EXPECT_EQ(d->dropped[0].text, "hallway");
  EXPECT_EQ(d->dropped[0].reason, "more than 2 targets");
}

TEST(RuleDecomposer, RejectsInstructionsWithoutTargets) {
  RuleDecomposer decomposer = makeDecomposer();
  for (const char* text : {"", "   ", "find", "please find the", "\x01\x02\x7f", "!!! ???"}) {
    auto d = decomposer.decompose(text);
    EXPECT_FALSE(d.hasValue()) << "'" << text << "'";
    EXPECT_EQ(d.status().code(), ErrorCode::kInvalidArgument) << "'" << text << "'";
  }
}

TEST(RuleDecomposer, OverLongInputIsRejected) {
  RuleDecomposer decomposer = makeDecomposer();
  std::string long_text = "the cup";
  while (long_text.size() <= 1024) long_text += " on the table";
  auto d = decomposer.decompose(long_text);
  ASSERT_FALSE(d.hasValue());
  EXPECT_EQ(d.status().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(d.status().message().find("at most 1024"), std::string::npos);
  // Ten megabytes are refused without being scanned character by character.
  auto huge = decomposer.decompose(std::string(10 * 1024 * 1024, 'a'));
  EXPECT_FALSE(huge.hasValue());
  // The limit is configurable.
  auto lex = Lexicon::loadFile(kLexiconPath);
  ASSERT_TRUE(lex.hasValue());
  RuleDecomposerConfig config;
  config.sanitize.max_instruction_bytes = 2048;
  RuleDecomposer roomy(std::move(*lex), config);
  EXPECT_TRUE(roomy.decompose(long_text).hasValue());
}

TEST(RuleDecomposer, ControlCharactersAreStripped) {
  RuleDecomposer decomposer = makeDecomposer();
  auto d =
      decomposer.decompose(std::string("find the re\x01mote\x1b on\xc2\x85the\x7f table\0", 33));
  ASSERT_TRUE(d.hasValue()) << d.status().toString();
  EXPECT_EQ(d->primary, "remote");
  EXPECT_EQ(d->instruction.find('\x1b'), std::string::npos);
  EXPECT_EQ(d->instruction.find('\0'), std::string::npos);
}

TEST(RuleDecomposer, IsThreadSafeToShare) {
  // decompose() is const over an immutable lexicon: the same object from two threads.
  RuleDecomposer decomposer = makeDecomposer();
  std::vector<std::string> a;
  std::vector<std::string> b;
  std::thread t1([&] {
    for (int i = 0; i < 50; ++i) a = decomposer.decompose("the cup on the table")->query_set;
  });
  std::thread t2([&] {
    for (int i = 0; i < 50; ++i) b = decomposer.decompose("the rug not in the bathroom")->query_set;
  });
  t1.join();
  t2.join();
  EXPECT_EQ(a, (std::vector<std::string>{"cup", "table"}));
  EXPECT_EQ(b, std::vector<std::string>{"rug"});
}

TEST(RuleDecomposer, RandomInputNeverBreaksTheInvariants) {
  // Word salad from the lexicon's own vocabulary plus random bytes: every result is either a
  // clear error or a decomposition with one primary target first in Q.
  RuleDecomposer decomposer = makeDecomposer();
  const std::vector<std::string> vocabulary = {
      "the",    "a",    "not",   "in",       "on",      "top", "of",   "next",
      "to",     "near", "far",   "from",     "between", "and", "find", "me",
      "please", "is",   "that",  "fire",     "room",    "dry", "my",   "hands",
      "towel",  "blue", "rug",   "bathroom", "isn't",   ",",   "!",    "\"",
      "'",      "-",    "{{x}}", "\xc3\xa9", "\x01"};
  std::mt19937 rng(42);
  for (int i = 0; i < 3000; ++i) {
    std::string text;
    const int n = static_cast<int>(rng() % 12);
    for (int k = 0; k < n; ++k) {
      if (rng() % 10 == 0) {
        text.push_back(static_cast<char>(rng() % 256));
      } else {
        text += vocabulary[rng() % vocabulary.size()];
      }
      text.push_back(' ');
    }
    auto d = decomposer.decompose(text);
    if (!d.hasValue()) {
      EXPECT_EQ(d.status().code(), ErrorCode::kInvalidArgument) << text;
      continue;
    }
    EXPECT_TRUE(decompositionFromJsonString(decompositionToJsonString(*d)).hasValue()) << text;
    if (!d->understood) {  // issue 17: nothing to search for, and why
      EXPECT_FALSE(d->not_understood_reason.empty()) << text;
      EXPECT_TRUE(d->primary.empty() && d->targets.empty() && d->query_set.empty()) << text;
      continue;
    }
    EXPECT_TRUE(d->not_understood_reason.empty()) << text;
    ASSERT_FALSE(d->query_set.empty()) << text;
    EXPECT_EQ(d->query_set.front(), d->primary) << text;
    EXPECT_FALSE(d->primary.empty()) << text;
    int primaries = 0;
    for (const DecomposedTarget& t : d->targets) {
      primaries += t.is_primary ? 1 : 0;
      EXPECT_FALSE(t.text.empty()) << text;
    }
    EXPECT_EQ(primaries, 1) << text;
    EXPECT_TRUE(decompositionFromJsonString(decompositionToJsonString(*d)).hasValue()) << text;
  }
}

TEST(RuleDecomposer, LooksLikeDemand) {
  RuleDecomposer decomposer = makeDecomposer();
  EXPECT_TRUE(decomposer.looksLikeDemand("the room is on fire!"));
  EXPECT_TRUE(decomposer.looksLikeDemand("I need to feed the cat"));
  EXPECT_FALSE(decomposer.looksLikeDemand("the cup on the table"));
}

}  // namespace
}  // namespace divnav
