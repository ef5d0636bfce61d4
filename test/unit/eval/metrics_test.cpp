// The MultiON metrics on hand-made episode results (definitions in metrics.hpp).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "divnav/eval/metrics.hpp"

namespace divnav::eval {
namespace {

TargetResult target(const std::string& kind, TargetOutcome o, double path = 0.0,
                    double shortest = -1.0) {
  TargetResult t;
  t.kind = kind;
  t.outcome = o;
  t.path_length_m = path;
  t.shortest_m = shortest;
  return t;
}

using O = TargetOutcome;

// MultiON protocol: e1 finds all 3; e2 finds 1 then a wrong FOUND ends it; e3 gives up on the
// first; e4 finds 2 then gives up.
std::vector<EpisodeResult> multiOnEpisodes() {
  EpisodeResult e1, e2, e3, e4;
  e1.targets = {target("simple", O::kSuccess, 10.0, 5.0),
                target("attribute", O::kSuccess, 4.0, 4.0),
                target("proximity", O::kSuccess, 2.0, 3.0)};
  e2.targets = {target("simple", O::kSuccess, 8.0, 2.0),
                target("proximity", O::kFalsePositive, 3.0, 3.0),
                target("demand", O::kNotAttempted)};
  e3.targets = {target("proximity", O::kNotFound, 20.0, 6.0), target("simple", O::kNotAttempted),
                target("simple", O::kNotAttempted)};
  e4.targets = {target("simple", O::kSuccess, 5.0, 5.0),
                target("fine-grained", O::kSuccess, 6.0, 3.0),
                target("non-proximity", O::kNotFound, 9.0)};
  return {e1, e2, e3, e4};
}

TEST(Metrics, MultiOnDefinitions) {
  const Summary s = summarize(multiOnEpisodes());
  EXPECT_EQ(s.episodes, 4);
  EXPECT_EQ(s.targets, 12);
  EXPECT_EQ(s.attempted, 9);
  EXPECT_EQ(s.successes, 6);
  EXPECT_EQ(s.false_positives, 1);
  EXPECT_EQ(s.not_found, 2);
  EXPECT_DOUBLE_EQ(s.srat, 6.0 / 9.0);
  EXPECT_DOUBLE_EQ(s.progress, (1.0 + 1.0 / 3 + 0.0 + 2.0 / 3) / 4);
  EXPECT_DOUBLE_EQ(s.success, 0.25);
  EXPECT_DOUBLE_EQ(s.fp_rate, 1.0 / 9.0);
  EXPECT_DOUBLE_EQ(s.tnf_rate, 2.0 / 9.0);
  EXPECT_NEAR(s.srat + s.fp_rate + s.tnf_rate, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.per_object_sr, 6.0 / 12.0);
  // SPL over the 8 attempted targets with a known shortest path (e4's third has none):
  // successes 5/10, 4/4, 3/3 (path shorter than l: capped at 1), 2/8, 5/5, 3/6.
  EXPECT_EQ(s.spl_targets, 8);
  EXPECT_NEAR(s.spl, (0.5 + 1.0 + 1.0 + 0.25 + 1.0 + 0.5) / 8, 1e-12);
  // By kind.
  EXPECT_EQ(s.by_kind.at("simple").targets, 5);
  EXPECT_EQ(s.by_kind.at("simple").attempted, 3);
  EXPECT_EQ(s.by_kind.at("simple").success, 3);
  EXPECT_EQ(s.by_kind.at("proximity").attempted, 3);
  EXPECT_EQ(s.by_kind.at("proximity").success, 1);
  EXPECT_EQ(s.by_kind.at("proximity").false_positive, 1);
  EXPECT_EQ(s.by_kind.at("proximity").not_found, 1);
  EXPECT_EQ(s.by_kind.at("demand").attempted, 0);
  EXPECT_EQ(s.by_kind.at("non-proximity").not_found, 1);
}

TEST(Metrics, RealWorldEveryTargetAttempted) {
  EpisodeResult e;
  e.targets = {target("simple", O::kFalsePositive), target("proximity", O::kSuccess),
               target("attribute", O::kSuccess)};
  const Summary s = summarize({e});
  EXPECT_EQ(s.attempted, 3);
  EXPECT_DOUBLE_EQ(s.per_object_sr, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.srat, s.per_object_sr);
  EXPECT_DOUBLE_EQ(s.fp_rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.success, 0.0);
  EXPECT_EQ(s.spl_targets, 0);
  EXPECT_DOUBLE_EQ(s.spl, 0.0);
}

// Table II's second grouping (by the number of stated relations), the TNF causes and the
// validation counts.
TEST(Metrics, ByRelationCountTnfCausesAndValidations) {
  auto eps = multiOnEpisodes();
  eps[0].targets[2].relations = 1;  // proximity, success
  eps[1].targets[1].relations = 2;  // proximity (two relations), false positive
  eps[2].targets[0].relations = 1;  // proximity, not found
  eps[2].targets[0].termination = "no_candidates";
  eps[3].targets[2].relations = 1;  // non-proximity, not found
  eps[3].targets[2].termination = "approach_timeout";
  eps[0].targets[2].validations = 2;
  eps[1].targets[1].validations = 1;
  eps[2].targets[1].validations = 5;  // not attempted: not counted
  eps[0].targets[1].primary_ok = false;
  const Summary s = summarize(eps);
  EXPECT_EQ(s.by_relations.at(0).attempted, 5);
  EXPECT_EQ(s.by_relations.at(0).success, 5);
  EXPECT_EQ(s.by_relations.at(0).primary_wrong, 1);
  EXPECT_EQ(s.by_relations.at(1).attempted, 3);
  EXPECT_EQ(s.by_relations.at(1).success, 1);
  EXPECT_EQ(s.by_relations.at(1).not_found, 2);
  EXPECT_EQ(s.by_relations.at(2).false_positive, 1);
  EXPECT_EQ(s.validations, 3);
  EXPECT_EQ(s.by_kind.at("proximity").validations, 3);
  EXPECT_EQ(s.tnf_causes.at("no_candidates"), 1);
  EXPECT_EQ(s.tnf_causes.at("approach_timeout"), 1);
  int causes = 0;
  for (const auto& [cause, n] : s.tnf_causes) causes += n;
  EXPECT_EQ(causes, s.not_found);
  const auto j = nlohmann::json::parse(summaryToJson(s));
  EXPECT_EQ(j["by_relations"]["1"]["attempted"], 3);
  EXPECT_EQ(j["tnf_causes"]["approach_timeout"], 1);
  EXPECT_EQ(j["validations"], 3);
}

TEST(Metrics, EmptyInputGivesZeros) {
  const Summary s = summarize({});
  EXPECT_EQ(s.episodes, 0);
  EXPECT_DOUBLE_EQ(s.srat, 0.0);
  EXPECT_DOUBLE_EQ(s.progress, 0.0);
}

TEST(Metrics, EpisodeJsonRoundTrip) {
  auto eps = multiOnEpisodes();
  eps[1].episode_id = 7;
  eps[1].method = "onemap";
  eps[1].targets[0].instruction = "find the \"cup\" on the table";
  eps[1].targets[0].termination = "found";
  EpisodeResult back;
  ASSERT_TRUE(episodeFromJson(episodeToJson(eps[1]), back));
  EXPECT_EQ(back.episode_id, 7);
  EXPECT_EQ(back.method, "onemap");
  ASSERT_EQ(back.targets.size(), 3u);
  EXPECT_EQ(back.targets[0].instruction, eps[1].targets[0].instruction);
  EXPECT_EQ(back.targets[1].outcome, O::kFalsePositive);
  EXPECT_EQ(back.targets[2].outcome, O::kNotAttempted);
  EXPECT_DOUBLE_EQ(back.targets[0].shortest_m, 2.0);
  eps[1].targets[0].relations = 2;
  eps[1].targets[0].query_set = {"cup", "table"};
  eps[1].targets[0].approach_timeouts = 1;
  eps[1].targets[0].primary_ok = false;
  ASSERT_TRUE(episodeFromJson(episodeToJson(eps[1]), back));
  EXPECT_EQ(back.targets[0].relations, 2);
  EXPECT_EQ(back.targets[0].query_set, (std::vector<std::string>{"cup", "table"}));
  EXPECT_EQ(back.targets[0].approach_timeouts, 1);
  EXPECT_FALSE(back.targets[0].primary_ok);
  EXPECT_FALSE(episodeFromJson("not json", back));
  EXPECT_FALSE(episodeFromJson("{\"targets\": 3}", back));
}

TEST(Metrics, MarkdownRowsHaveEveryColumn) {
  const Summary s = summarize(multiOnEpisodes());
  const std::string row = summaryMarkdown("divnav", s);
  EXPECT_NE(row.find("| divnav | 4 | 9/12 | 0.67 |"), std::string::npos) << row;
  EXPECT_NE(
      kindTableMarkdown("divnav", s).find("| divnav | proximity | 3/3 | 0.33 | 0.33 | 0.33 |"),
      std::string::npos);
}

}  // namespace
}  // namespace divnav::eval
