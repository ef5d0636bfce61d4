// Issue 17: non-proximity, multi-relation and unsatisfiable instructions keep every relation with
// its kind (RelationConstraint), additively: Q and `dropped` stay what DIV-Nav-as-published
// gives. Relation kinds by phrase; the JSON forms (decomposition and LVLM reply).
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "deploy_lexicon.hpp"
#include "divnav/language/decomposition_json.hpp"
#include "divnav/language/lvlm_decomposer.hpp"
#include "divnav/language/relation_kind.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace divnav {
namespace {

using test::decomposer;
using test::kLexiconPath;

using K = RelationKind;

struct Rel {
  K kind;
  std::string relation;
  std::vector<std::string> related;
  float radius_m = -1.0f;  ///< -1: none stated.
  bool mapped = true;
};

struct Case {
  std::string instruction;
  std::string primary;
  std::vector<std::string> query_set;
  std::vector<Rel> relations;
};

// Written by hand. Q is what the decomposer gave before issue 17 (non-proximity targets are not
// in it; the directional and "between" phrases are proximity in the lexicon, so they are).
const std::vector<Case> kCases = {
    // negative containment
    {"the chair not in the kitchen",
     "chair",
     {"chair"},
     {{K::kNegativeContainment, "not in", {"kitchen"}}}},
    {"find the cup that is not inside the cupboard",
     "cup",
     {"cup"},
     {{K::kNegativeContainment, "not inside", {"cupboard"}}}},
    {"the towel outside the bathroom",
     "towel",
     {"towel"},
     {{K::kNegativeContainment, "outside", {"bathroom"}}}},
    {"the shoes outside of the closet",
     "shoes",
     {"shoes"},
     {{K::kNegativeContainment, "outside of", {"closet"}}}},
    {"a plant that isn't in the living room",
     "plant",
     {"plant"},
     {{K::kNegativeContainment, "not in", {"living room"}}}},
    {"the plate not on the table",
     "plate",
     {"plate"},
     {{K::kNegativeContainment, "not on", {"table"}}}},
    {"the pillow that is never on the sofa",
     "pillow",
     {"pillow"},
     {{K::kNegativeContainment, "not on", {"sofa"}}}},
    {"a toy that is outside the playroom",
     "toy",
     {"toy"},
     {{K::kNegativeContainment, "outside", {"playroom"}}}},
    {"the laptop not within the office",
     "laptop",
     {"laptop"},
     {{K::kNegativeContainment, "not within", {"office"}}}},
    // negative proximity
    {"the lamp not near the bed", "lamp", {"lamp"}, {{K::kNegativeProximity, "not near", {"bed"}}}},
    {"a chair away from the window",
     "chair",
     {"chair"},
     {{K::kNegativeProximity, "away from", {"window"}}}},
    {"the sofa not next to the tv",
     "sofa",
     {"sofa"},
     {{K::kNegativeProximity, "not next to", {"tv"}}}},
    {"a room without windows", "room", {"room"}, {{K::kNegativeProximity, "without", {"windows"}}}},
    {"the picture not above the fireplace",
     "picture",
     {"picture"},
     {{K::kNegativeProximity, "not above", {"fireplace"}}}},
    {"the lamp that is not by the bed",
     "lamp",
     {"lamp"},
     {{K::kNegativeProximity, "not by", {"bed"}}}},
    {"the laptop away from the kitchen",
     "laptop",
     {"laptop"},
     {{K::kNegativeProximity, "away from", {"kitchen"}}}},
    {"the cushion apart from the others",
     "cushion",
     {"cushion"},
     {{K::kNegativeProximity, "apart from", {"others"}}}},
    // far from
    {"the mug far from the sink", "mug", {"mug"}, {{K::kFarFrom, "far from", {"sink"}}}},
    {"the rug far away from the sofa", "rug", {"rug"}, {{K::kFarFrom, "far away from", {"sofa"}}}},
    {"the mug not far from the kettle",
     "mug",
     {"mug", "kettle"},
     {{K::kProximity, "not far from", {"kettle"}}}},
    // between
    {"the stool between the table and the fridge",
     "stool",
     {"stool", "table", "fridge"},
     {{K::kBetween, "between", {"table", "fridge"}}}},
    {"the plant between the window and the door",
     "plant",
     {"plant", "window", "door"},
     {{K::kBetween, "between", {"window", "door"}}}},
    {"the dog not between the sofa and the table",
     "dog",
     {"dog"},
     {{K::kOther, "not between", {"sofa", "table"}, -1.0f, false}}},
    {"the ball between the sofa",
     "ball",
     {"ball", "sofa"},
     {{K::kBetween, "between", {"sofa"}, -1.0f, false}}},  // one text: not mapped
    // directional (validation only)
    {"the lamp to the left of the sofa",
     "lamp",
     {"lamp", "sofa"},
     {{K::kDirectional, "to the left of", {"sofa"}, -1.0f, false}}},
    {"the bin right of the desk",
     "bin",
     {"bin", "desk"},
     {{K::kDirectional, "right of", {"desk"}, -1.0f, false}}},
    {"the plant in front of the window",
     "plant",
     {"plant", "window"},
     {{K::kDirectional, "in front of", {"window"}, -1.0f, false}}},
    {"the bag behind the couch",
     "bag",
     {"bag", "couch"},
     {{K::kDirectional, "behind", {"couch"}, -1.0f, false}}},
    {"the box not behind the door",
     "box",
     {"box"},
     {{K::kDirectional, "not behind", {"door"}, -1.0f, false}}},
    // multi-relation and chains
    {"the lamp on the desk next to the window",
     "lamp",
     {"lamp", "desk", "window"},
     {{K::kProximity, "on", {"desk"}}, {K::kProximity, "next to", {"window"}}}},
    {"the cup on the table in the kitchen",
     "cup",
     {"cup", "table", "kitchen"},
     {{K::kProximity, "on", {"table"}}, {K::kProximity, "in", {"kitchen"}}}},
    {"the book on the shelf not in the bedroom",
     "book",
     {"book", "shelf"},
     {{K::kProximity, "on", {"shelf"}}, {K::kNegativeContainment, "not in", {"bedroom"}}}},
    {"the chair near the window far from the door",
     "chair",
     {"chair", "window"},
     {{K::kProximity, "near", {"window"}}, {K::kFarFrom, "far from", {"door"}}}},
    {"a vase between the lamp and the clock on the shelf",
     "vase",
     {"vase", "lamp", "clock", "shelf"},
     {{K::kBetween, "between", {"lamp", "clock"}}, {K::kProximity, "on", {"shelf"}}}},
    {"the umbrella by the door outside the kitchen",
     "umbrella",
     {"umbrella", "door"},
     {{K::kProximity, "by", {"door"}}, {K::kNegativeContainment, "outside", {"kitchen"}}}},
    {"the blanket on the bed far from the window in the bedroom",
     "blanket",
     {"blanket", "bed", "bedroom"},
     {{K::kProximity, "on", {"bed"}},
      {K::kFarFrom, "far from", {"window"}},
      {K::kProximity, "in", {"bedroom"}}}},
    {"the rug outside the bathroom and not near the sink",
     "rug",
     {"rug"},
     {{K::kNegativeContainment, "outside", {"bathroom"}},
      {K::kNegativeProximity, "not near", {"sink"}}}},
    {"the lamp to the right of the tv near the sofa",
     "lamp",
     {"lamp", "tv", "sofa"},
     {{K::kDirectional, "to the right of", {"tv"}, -1.0f, false},
      {K::kProximity, "near", {"sofa"}}}},
    {"the picture on the wall in the hallway",
     "picture",
     {"picture", "wall", "hallway"},
     {{K::kProximity, "on", {"wall"}}, {K::kProximity, "in", {"hallway"}}}},
    // stated distances
    {"the cat within 2 meters of the sofa",
     "cat",
     {"cat", "2 meters of sofa"},
     {{K::kProximity, "within", {"sofa"}, 2.0f}}},
    {"the chair at least 3 meters away from the stove",
     "chair",
     {"chair", "least 3 meters"},
     {{K::kNegativeProximity, "away from", {"stove"}, 3.0f}}},
    {"the bottle far from the sink by 1.5 m",
     "bottle",
     {"bottle", "1 5 m"},
     {{K::kFarFrom, "far from", {"sink"}}}},  // a trailing distance is not a radius
    {"the plant not within 50 cm of the heater",
     "plant",
     {"plant"},
     {{K::kNegativeContainment, "not within", {"heater"}, 0.5f}}},
    // unsatisfiable in some houses: the decomposer keeps the constraint as stated
    {"the towel in the bedroom",
     "towel",
     {"towel", "bedroom"},
     {{K::kProximity, "in", {"bedroom"}}}},
    {"the bathtub in the kitchen",
     "bathtub",
     {"bathtub", "kitchen"},
     {{K::kProximity, "in", {"kitchen"}}}},
    // no relation: none
    {"a towel", "towel", {"towel", "bathroom"}, {}},
};

TEST(RelationDecomposition, KeepsEveryRelationWithItsKind) {
  const RuleDecomposer& rules = decomposer();
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.instruction);
    auto d = rules.decomposeConst(c.instruction);
    ASSERT_TRUE(d.hasValue()) << d.status().toString();
    EXPECT_TRUE(d->understood) << d->not_understood_reason;
    EXPECT_EQ(d->primary, c.primary);
    EXPECT_EQ(d->query_set, c.query_set);
    ASSERT_EQ(d->relations.size(), c.relations.size());
    for (std::size_t i = 0; i < c.relations.size(); ++i) {
      const Rel& want = c.relations[i];
      const RelationConstraint& got = d->relations[i];
      EXPECT_EQ(got.kind, want.kind) << i << ": " << relationKindName(got.kind);
      EXPECT_EQ(got.relation, want.relation) << i;
      EXPECT_EQ(got.related, want.related) << i;
      EXPECT_EQ(got.mapped, want.mapped) << i;
      if (want.radius_m < 0.0f) {
        EXPECT_FALSE(got.radius_m.has_value()) << i;
      } else {
        ASSERT_TRUE(got.radius_m.has_value()) << i;
        EXPECT_FLOAT_EQ(*got.radius_m, want.radius_m) << i;
      }
    }
  }
  EXPECT_GE(kCases.size(), 40u);
}

TEST(RelationDecomposition, RelationsAreBoundedLikeTheQuerySet) {
  RuleDecomposerConfig config;
  config.max_targets = 2;
  auto lex = Lexicon::loadFile(kLexiconPath);
  ASSERT_TRUE(lex.hasValue());
  RuleDecomposer rules(std::move(*lex), config);
  auto d = rules.decomposeConst("the cup on the table near the sink by the window in the kitchen");
  ASSERT_TRUE(d.hasValue());
  EXPECT_EQ(d->query_set, (std::vector<std::string>{"cup", "table"}));
  ASSERT_EQ(d->relations.size(), 2u);
  EXPECT_EQ(d->relations[1].related, std::vector<std::string>{"sink"});
}

TEST(RelationDecomposition, UnderstoodInstructionsWithAClauseWordAreNotCut) {
  // Sentences whose primary is a clean object are not touched by the not-understood rule.
  auto d = decomposer().decomposeConst("I'm looking for the remote on the table.");
  ASSERT_TRUE(d.hasValue());
  EXPECT_TRUE(d->understood);
  EXPECT_EQ(d->primary, "remote");
  // Leftover words of a sentence are not a primary.
  for (const char* s : {"is it possible to find it", "what is that", "where did it go"}) {
    auto n = decomposer().decomposeConst(s);
    ASSERT_TRUE(n.hasValue()) << s;
    EXPECT_FALSE(n->understood) << s << " -> " << n->primary;
    EXPECT_TRUE(n->query_set.empty()) << s;
  }
}

TEST(RelationKindText, NamesRoundTripAndPhrasesMapToKinds) {
  for (RelationKind k : kAllRelationKinds) {
    EXPECT_EQ(relationKindFromName(relationKindName(k)), k);
  }
  EXPECT_FALSE(relationKindFromName("near").has_value());
  const std::vector<std::pair<std::string, RelationKind>> table = {
      {"in", K::kProximity},
      {"on top of", K::kProximity},
      {"next to", K::kProximity},
      {"with", K::kProximity},
      {"not in", K::kNegativeContainment},
      {"not inside", K::kNegativeContainment},
      {"outside", K::kNegativeContainment},
      {"outside of", K::kNegativeContainment},
      {"isn't in", K::kNegativeContainment},
      {"not near", K::kNegativeProximity},
      {"away from", K::kNegativeProximity},
      {"not next to", K::kNegativeProximity},
      {"without", K::kNegativeProximity},
      {"far from", K::kFarFrom},
      {"far away from", K::kFarFrom},
      {"not far from", K::kProximity},
      {"not outside", K::kProximity},
      {"between", K::kBetween},
      {"not between", K::kOther},
      {"left of", K::kDirectional},
      {"to the left of", K::kDirectional},
      {"right of", K::kDirectional},
      {"in front of", K::kDirectional},
      {"behind", K::kDirectional},
      {"not behind", K::kDirectional},
      {"", K::kOther},
  };
  for (const auto& [phrase, kind] : table) {
    EXPECT_EQ(relationKindOf(phrase), kind) << phrase;
  }
  EXPECT_TRUE(isMappedRelation(K::kFarFrom));
  EXPECT_FALSE(isMappedRelation(K::kDirectional));
  EXPECT_FALSE(isMappedRelation(K::kOther));
}

TEST(RelationDistance, LeadingDistancesInWords) {
  const auto dist = [](const std::string& text) { return leadingDistance(tokenizeWords(text)); };
  ASSERT_TRUE(dist("2 meters of sofa"));
  EXPECT_FLOAT_EQ(dist("2 meters of sofa")->first, 2.0f);
  EXPECT_EQ(dist("2 meters of sofa")->second, 3u);
  EXPECT_FLOAT_EQ(dist("at least 1.5 m from the sink")->first, 1.5f);
  EXPECT_FLOAT_EQ(dist("three feet away from it")->first, 3.0f * 0.3048f);
  EXPECT_FLOAT_EQ(dist("50 cm")->first, 0.5f);
  EXPECT_FALSE(dist("2 sofas"));
  EXPECT_FALSE(dist("sofa"));
  EXPECT_FALSE(dist("0 m"));
  EXPECT_FALSE(dist("500 m"));
}

// ---------------------------------------------------------------------------------------------
// JSON

TEST(RelationJson, DecompositionRoundTripKeepsRelationsAndNotUnderstood) {
  auto d = decomposer().decomposeConst("the stool between the table and the fridge far from 2 m");
  ASSERT_TRUE(d.hasValue());
  auto back = decompositionFromJsonString(decompositionToJsonString(*d));
  ASSERT_TRUE(back.hasValue()) << back.status().toString();
  ASSERT_EQ(back->relations.size(), d->relations.size());
  for (std::size_t i = 0; i < d->relations.size(); ++i) {
    EXPECT_EQ(back->relations[i].kind, d->relations[i].kind);
    EXPECT_EQ(back->relations[i].related, d->relations[i].related);
    EXPECT_EQ(back->relations[i].radius_m, d->relations[i].radius_m);
    EXPECT_EQ(back->relations[i].mapped, d->relations[i].mapped);
  }
  auto n = decomposer().decomposeConst("I'm bored");
  ASSERT_TRUE(n.hasValue());
  auto nback = decompositionFromJson(decompositionToJson(*n));
  ASSERT_TRUE(nback.hasValue()) << nback.status().toString();
  EXPECT_FALSE(nback->understood);
  EXPECT_EQ(nback->not_understood_reason, n->not_understood_reason);
}

TEST(RelationJson, MalformedRelationsAndNotUnderstoodAreRejected) {
  auto d = decomposer().decomposeConst("the mug far from the sink");
  ASSERT_TRUE(d.hasValue());
  const nlohmann::json good = decompositionToJson(*d);
  ASSERT_TRUE(decompositionFromJson(good).hasValue());
  // Without issue 17's fields (an older file): accepted.
  nlohmann::json old = good;
  old.erase("relations");
  old.erase("understood");
  old.erase("not_understood_reason");
  ASSERT_TRUE(decompositionFromJson(old).hasValue());
  std::vector<nlohmann::json> bad;
  auto edit = [&](auto f) {
    nlohmann::json j = good;
    f(j);
    bad.push_back(j);
  };
  edit([](nlohmann::json& j) { j["relations"] = "far from sink"; });
  edit([](nlohmann::json& j) { j["relations"][0]["kind"] = "far"; });
  edit([](nlohmann::json& j) { j["relations"][0]["kind"] = "negative_proximity"; });  // mismatch
  edit([](nlohmann::json& j) { j["relations"][0]["related"] = nlohmann::json::array(); });
  edit([](nlohmann::json& j) {
    j["relations"][0]["related"] = nlohmann::json::array({"a", "b", "c"});
  });
  edit([](nlohmann::json& j) { j["relations"][0]["related"] = nlohmann::json::array({""}); });
  edit([](nlohmann::json& j) { j["relations"][0]["radius_m"] = -1; });
  edit([](nlohmann::json& j) { j["relations"][0]["radius_m"] = "2"; });
  edit([](nlohmann::json& j) { j["relations"][0]["radius_m"] = 1e-60; });  // 0 as a float
  edit([](nlohmann::json& j) { j["relations"][0]["mapped"] = false; });    // far from is mapped
  edit([](nlohmann::json& j) { j["relations"][0]["extra"] = 1; });
  edit([](nlohmann::json& j) { j["relations"][0].erase("mapped"); });
  edit([](nlohmann::json& j) { j["relations"][0]["relation"] = ""; });
  edit([](nlohmann::json& j) { j["understood"] = "yes"; });
  edit([](nlohmann::json& j) { j["understood"] = false; });  // no reason, targets not empty
  edit([](nlohmann::json& j) { j["not_understood_reason"] = "why"; });  // but understood
  edit([](nlohmann::json& j) {
    j["understood"] = false;
    j["not_understood_reason"] = "why";  // targets and Q still there
  });
  for (std::size_t i = 0; i < bad.size(); ++i) {
    auto r = decompositionFromJson(bad[i]);
    EXPECT_FALSE(r.hasValue()) << i << ": " << bad[i].dump();
    if (!r.hasValue()) {
      EXPECT_EQ(r.status().code(), ErrorCode::kParse) << i;
    }
  }
}

// The LVLM reply's optional "relations".
class ReplyRelations : public ::testing::Test {
 protected:
  Expected<Decomposition> parse(const std::string& instruction, const nlohmann::json& reply) {
    auto rules = decomposer().decomposeConst(instruction);
    return parseDecompositionReply(reply.dump(), instruction, decomposer(),
                                   rules ? &rules.value() : nullptr, ReplyLimits{}, "m");
  }
  static nlohmann::json reply(const nlohmann::json& relations) {
    nlohmann::json r = {
        {"primary", "mug"},
        {"targets",
         {{{"text", "mug"}, {"kind", "explicit"}, {"relation", ""}, {"primary", true}},
          {{"text", "sink"}, {"kind", "explicit"}, {"relation", "far from"}, {"primary", false}},
          {{"text", "kitchen"}, {"kind", "explicit"}, {"relation", "in"}, {"primary", false}}}}};
    if (!relations.is_null()) r["relations"] = relations;
    return r;
  }
  const std::string instruction_ = "the mug far from the sink in the kitchen";
};

TEST_F(ReplyRelations, AcceptedWithAndWithoutTheField) {
  nlohmann::json far = nlohmann::json::object();
  far["kind"] = "far_from";
  far["relation"] = "far from";
  far["related"] = nlohmann::json::array({"sink"});
  far["radius_m"] = 3.0;
  nlohmann::json in = nlohmann::json::object();
  in["kind"] = "proximity";
  in["relation"] = "in";
  in["related"] = nlohmann::json::array({"kitchen"});
  in["radius_m"] = nullptr;
  auto with = parse(instruction_, reply(nlohmann::json::array({far, in})));
  ASSERT_TRUE(with.hasValue()) << with.status().toString();
  ASSERT_EQ(with->relations.size(), 2u);
  EXPECT_EQ(with->relations[0].kind, RelationKind::kFarFrom);
  ASSERT_TRUE(with->relations[0].radius_m.has_value());
  EXPECT_EQ(*with->relations[0].radius_m, 3.0f);
  EXPECT_EQ(with->query_set, (std::vector<std::string>{"mug", "kitchen"}));  // as before
  auto without = parse(instruction_, reply(nullptr));
  ASSERT_TRUE(without.hasValue()) << without.status().toString();
  ASSERT_EQ(without->relations.size(), 2u);  // derived from the targets
  EXPECT_EQ(without->relations[0].kind, RelationKind::kFarFrom);
  EXPECT_EQ(without->relations[1].kind, RelationKind::kProximity);
}

TEST_F(ReplyRelations, MalformedOnesAreRejected) {
  nlohmann::json far = nlohmann::json::object();
  far["kind"] = "far_from";
  far["relation"] = "far from";
  far["related"] = nlohmann::json::array({"sink"});
  far["radius_m"] = nullptr;
  nlohmann::json in = far;
  in["kind"] = "proximity";
  in["relation"] = "in";
  in["related"] = nlohmann::json::array({"kitchen"});
  std::vector<nlohmann::json> bad;
  bad.push_back(reply("far from sink"));
  bad.push_back(reply(nlohmann::json::array({far})));  // "in kitchen" missing
  auto with = [&](const char* key, const nlohmann::json& value) {
    nlohmann::json f = far;
    f[key] = value;
    bad.push_back(reply(nlohmann::json::array({f, in})));
  };
  with("kind", "negative_proximity");  // does not match "far from"
  with("kind", "near");
  with("kind", 3);
  with("relation", "close by the");
  with("related", nlohmann::json::array({"stove"}));        // not a target
  with("related", nlohmann::json::array({"sink", "mug"}));  // two texts for far from
  with("related", nlohmann::json::array());
  with("related", "sink");
  with("radius_m", 0);
  with("radius_m", 1000);
  with("radius_m", "3 m");
  with("extra", true);
  nlohmann::json no_radius = far;
  no_radius.erase("radius_m");
  bad.push_back(reply(nlohmann::json::array({no_radius, in})));
  nlohmann::json many = nlohmann::json::array();
  for (int i = 0; i < 9; ++i) many.push_back(in);
  bad.push_back(reply(many));
  for (std::size_t i = 0; i < bad.size(); ++i) {
    auto r = parse(instruction_, bad[i]);
    EXPECT_FALSE(r.hasValue()) << i << ": " << bad[i].dump();
    if (!r.hasValue()) {
      EXPECT_EQ(r.status().code(), ErrorCode::kParse) << i;
    }
  }
}

}  // namespace
}  // namespace divnav
