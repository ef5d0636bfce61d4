// JSON form of a Decomposition: both directions, and strict rejection of malformed input.
#include <gtest/gtest.h>

#include <string>

#include "divnav/language/decomposition_json.hpp"

namespace divnav {
namespace {

using nlohmann::json;

Decomposition sample() {
  Decomposition d;
  d.instruction = "the blue rug not in the bathroom, near the sofa";
  d.primary = "blue rug";
  d.targets = {{"blue rug", TargetKind::kExplicit, true, "", true, {"blue"}},
               {"bathroom", TargetKind::kExplicit, false, "not in", false, {}},
               {"sofa", TargetKind::kExplicit, false, "near", true, {}},
               {"living room", TargetKind::kInferred, false, "in", true, {}}};
  d.query_set = {"blue rug", "sofa", "living room"};
  d.dropped = {{"bathroom", "non-proximity relation 'not in'"}};
  d.source = "lvlm:phi-4";
  return d;
}

TEST(DecompositionJson, RoundTripKeepsEveryField) {
  const Decomposition d = sample();
  const json j = decompositionToJson(d);
  EXPECT_EQ(j["targets"][3]["kind"], "inferred");
  EXPECT_EQ(j["targets"][1]["proximity"], false);
  auto back = decompositionFromJson(j);
  ASSERT_TRUE(back.hasValue()) << back.status().toString();
  EXPECT_EQ(back->instruction, d.instruction);
  EXPECT_EQ(back->primary, d.primary);
  EXPECT_EQ(back->query_set, d.query_set);
  EXPECT_EQ(back->source, d.source);
  ASSERT_EQ(back->targets.size(), d.targets.size());
  for (std::size_t i = 0; i < d.targets.size(); ++i) {
    EXPECT_EQ(back->targets[i].text, d.targets[i].text);
    EXPECT_EQ(back->targets[i].kind, d.targets[i].kind);
    EXPECT_EQ(back->targets[i].is_primary, d.targets[i].is_primary);
    EXPECT_EQ(back->targets[i].relation, d.targets[i].relation);
    EXPECT_EQ(back->targets[i].proximity, d.targets[i].proximity);
    EXPECT_EQ(back->targets[i].attributes, d.targets[i].attributes);
  }
  ASSERT_EQ(back->dropped.size(), 1u);
  EXPECT_EQ(back->dropped[0].reason, d.dropped[0].reason);
  // The ordered string form carries the same content, fields in the documented order.
  const std::string text = decompositionToJsonString(d, 2);
  EXPECT_LT(text.find("\"instruction\""), text.find("\"primary\""));
  EXPECT_EQ(json::parse(text), j);
}

TEST(DecompositionJson, NonAsciiIsEscapedAndKept) {
  Decomposition d = sample();
  d.instruction = "the caf\xc3\xa9 table";
  const std::string text = decompositionToJsonString(d);
  EXPECT_NE(text.find("\\u00e9"), std::string::npos);
  auto back = decompositionFromJsonString(text);
  ASSERT_TRUE(back.hasValue());
  EXPECT_EQ(back->instruction, d.instruction);
}

TEST(DecompositionJson, MalformedInputIsRejected) {
  const json good = decompositionToJson(sample());
  auto variant = [&](auto edit) {
    json j = good;
    edit(j);
    return j;
  };
  const std::vector<std::pair<std::string, json>> bad = {
      {"not an object", json::array()},
      {"unknown key", variant([](json& j) { j["extra"] = 1; })},
      {"missing source", variant([](json& j) { j.erase("source"); })},
      {"primary wrong type", variant([](json& j) { j["primary"] = 3; })},
      {"targets empty", variant([](json& j) { j["targets"] = json::array(); })},
      {"target unknown key", variant([](json& j) { j["targets"][0]["score"] = 1; })},
      {"target missing kind", variant([](json& j) { j["targets"][0].erase("kind"); })},
      {"bad kind", variant([](json& j) { j["targets"][1]["kind"] = "guessed"; })},
      {"proximity wrong type", variant([](json& j) { j["targets"][1]["proximity"] = "no"; })},
      {"attributes wrong type", variant([](json& j) { j["targets"][0]["attributes"] = "blue"; })},
      {"two primaries", variant([](json& j) { j["targets"][1]["primary"] = true; })},
      {"no primary", variant([](json& j) { j["targets"][0]["primary"] = false; })},
      {"primary text mismatch", variant([](json& j) { j["primary"] = "rug"; })},
      {"query set not starting with primary", variant([](json& j) {
         j["query_set"] = json::array({"sofa", "blue rug"});
       })},
      {"query set with a number", variant([](json& j) { j["query_set"][1] = 1; })},
      {"dropped entry without reason", variant([](json& j) { j["dropped"][0].erase("reason"); })},
      {"empty target text", variant([](json& j) { j["targets"][2]["text"] = ""; })},
  };
  for (const auto& [what, j] : bad) {
    auto d = decompositionFromJson(j);
    EXPECT_FALSE(d.hasValue()) << what;
    EXPECT_EQ(d.status().code(), ErrorCode::kParse) << what;
  }
  EXPECT_FALSE(decompositionFromJsonString("{\"instruction\": ").hasValue());
  EXPECT_FALSE(decompositionFromJsonString("").hasValue());
}

}  // namespace
}  // namespace divnav
