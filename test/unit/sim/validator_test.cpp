// SIMULATION ONLY: the simulated validator's answers and error rates.
#include "divnav/sim/sim_validator.hpp"

#include <gtest/gtest.h>

#include "divnav/sim/vocabulary.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

Decomposition remoteOn(const std::string& support, const std::string& relation = "on") {
  Decomposition d;
  d.instruction = "find the remote " + relation + " the " + support;
  d.primary = "remote";
  DecomposedTarget primary;
  primary.text = "remote";
  primary.is_primary = true;
  DecomposedTarget other;
  other.text = support;
  other.relation = relation;
  other.proximity = relation.rfind("not", 0) != 0;
  d.targets = {primary, other};
  d.query_set = {"remote", support};
  return d;
}

/// Label image 100x100: floor, with remote `id` in [40, 60)^2.
std::vector<std::uint32_t> remoteImage(std::uint32_t id) {
  std::vector<std::uint32_t> img(100 * 100, 1u);
  for (int v = 40; v < 60; ++v) {
    for (int u = 40; u < 60; ++u) img[static_cast<std::size_t>(v) * 100 + u] = id;
  }
  return img;
}

TEST(SimValidator, GroundTruthChecksPresenceAndTheRecordedRelation) {
  const Scene s = testing::makeTwoRemotesRoom();  // remote 6 on the table, remote 7 on the sofa
  auto val = SimValidator::create(s, SimValidatorConfig{});
  ASSERT_TRUE(val.hasValue());
  const auto on_table = remoteImage(6), on_sofa = remoteImage(7);
  ValidationRequest req;
  req.box = {38, 38, 62, 62};
  req.decomposition = remoteOn("table");
  req.image.labels = {on_table.data(), 100, 100};
  auto r = val->groundTruth(req);
  ASSERT_TRUE(r.hasValue());
  EXPECT_TRUE(r->primary_present);
  EXPECT_TRUE(r->constraint_holds);
  req.image.labels = {on_sofa.data(), 100, 100};
  r = val->groundTruth(req);
  ASSERT_TRUE(r.hasValue());
  EXPECT_TRUE(r->primary_present);
  EXPECT_FALSE(r->constraint_holds);
  // Synonym of the support and a room constraint.
  req.decomposition = remoteOn("couch");
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  req.decomposition = remoteOn("living room", "in");
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  req.decomposition = remoteOn("living room", "not in");
  EXPECT_FALSE(val->groundTruth(req)->confirmed());
  // The box misses the remote: not present.
  req.box = {0, 0, 20, 20};
  EXPECT_FALSE(val->groundTruth(req)->primary_present);
}

TEST(SimValidator, AttributesOfThePrimaryTargetArePartOfTheConstraint) {
  Scene s = testing::makeTwoRemotesRoom();
  s.instances[5].attributes.colour = "blue";  // remote 6, on the table
  s.instances[6].attributes.colour = "red";   // remote 7, on the sofa
  s.instances[6].attributes.size = "small";
  auto val = SimValidator::create(s, SimValidatorConfig{});
  ASSERT_TRUE(val.hasValue());
  const auto blue = remoteImage(6), red = remoteImage(7);
  ValidationRequest req;
  req.box = {38, 38, 62, 62};
  Decomposition d = remoteOn("table");
  d.primary = "blue remote";
  d.targets[0].text = "blue remote";
  d.targets.resize(1);  // no relation: the attribute alone
  req.decomposition = d;
  req.image.labels = {blue.data(), 100, 100};
  auto r = val->groundTruth(req);
  ASSERT_TRUE(r.hasValue());
  EXPECT_TRUE(r->confirmed()) << r->reason;
  req.image.labels = {red.data(), 100, 100};
  r = val->groundTruth(req);
  ASSERT_TRUE(r.hasValue());
  EXPECT_TRUE(r->primary_present) << r->reason;  // a remote is there, just not a blue one
  EXPECT_FALSE(r->constraint_holds) << r->reason;
  req.decomposition.primary = "small red remote";
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  // Attribute and relation together: the blue remote is on the table, not on the sofa.
  req.decomposition = remoteOn("sofa");
  req.decomposition.primary = "blue remote";
  req.image.labels = {blue.data(), 100, 100};
  EXPECT_FALSE(val->groundTruth(req)->constraint_holds);
  req.decomposition = remoteOn("table");
  req.decomposition.primary = "blue remote";
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
}

// Issue 10, defect 1: an inferred place steers the search only. "find the remote" gets the
// inferred "in the kitchen" from the rules; the remote in the living room is still the remote.
TEST(SimValidator, InferredAndImpliedTargetsAreNotConstraints) {
  const Scene s = testing::makeTwoRemotesRoom();  // one living room
  auto val = SimValidator::create(s, SimValidatorConfig{});
  ASSERT_TRUE(val.hasValue());
  const auto on_table = remoteImage(6);
  ValidationRequest req;
  req.box = {38, 38, 62, 62};
  req.image.labels = {on_table.data(), 100, 100};
  req.decomposition = remoteOn("kitchen", "in");
  EXPECT_FALSE(val->groundTruth(req)->confirmed());  // stated: "the remote in the kitchen"
  req.decomposition.targets[1].kind = TargetKind::kInferred;
  auto r = val->groundTruth(req);
  ASSERT_TRUE(r.hasValue());
  EXPECT_TRUE(r->confirmed()) << r->reason;
  EXPECT_NE(r->reason.find("no constraint to check"), std::string::npos) << r->reason;
  req.decomposition.targets[1].kind = TargetKind::kImplied;
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  // A stated constraint next to an inferred one: the stated one decides.
  Decomposition d = remoteOn("sofa");
  DecomposedTarget room;
  room.text = "kitchen";
  room.kind = TargetKind::kInferred;
  room.relation = "in";
  d.targets.push_back(room);
  req.decomposition = d;
  EXPECT_FALSE(val->groundTruth(req)->confirmed());  // on the table, not on the sofa
  d.targets[1].text = "table";
  req.decomposition = d;
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
}

// A fine-grained name is that object: "the mantel clock" is not confirmed on another clock.
TEST(SimValidator, AFineGrainedNameIsThatObject) {
  Scene s = testing::makeEmptyRoom();
  const auto mantel =
      testing::addBox(s, "clock", InstanceKind::kObject, {1, 1, 0}, {1.2, 1.1, 0.2});
  const auto plain = testing::addBox(s, "clock", InstanceKind::kObject, {3, 1, 0}, {3.2, 1.1, 0.2});
  s.instances[mantel - 1].attributes.fine_name = "mantel clock";
  s.instances[mantel - 1].attributes.colour = "white";
  auto val = SimValidator::create(s, SimValidatorConfig{});
  ASSERT_TRUE(val.hasValue());
  const auto img_mantel = remoteImage(mantel), img_plain = remoteImage(plain);
  ValidationRequest req;
  req.box = {38, 38, 62, 62};
  Decomposition d;
  d.primary = "mantel clock";
  DecomposedTarget t;
  t.text = "mantel clock";
  t.is_primary = true;
  d.targets = {t};
  req.decomposition = d;
  req.image.labels = {img_mantel.data(), 100, 100};
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  req.image.labels = {img_plain.data(), 100, 100};
  auto r = val->groundTruth(req);
  ASSERT_TRUE(r.hasValue());
  EXPECT_FALSE(r->primary_present) << r->reason;
  req.decomposition.primary = "clock";  // any clock is a clock
  req.decomposition.targets[0].text = "clock";
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  req.decomposition.primary = "white mantel clock";  // attributes in front of the fine name
  req.image.labels = {img_mantel.data(), 100, 100};
  EXPECT_TRUE(val->groundTruth(req)->confirmed());
  EXPECT_EQ(fineNameOf("the white mantel clock"), "mantel clock");
  EXPECT_EQ(fineNameOf("clock"), "");
  EXPECT_EQ(fineNameOf("cookbook"), "cookbook");
}

TEST(SimValidator, ErrorRatesAsConfigured) {
  const Scene s = testing::makeTwoRemotesRoom();
  SimValidatorConfig c;
  c.false_reject_rate = 0.2;
  c.false_accept_rate = 0.1;
  auto val = SimValidator::create(s, c);
  ASSERT_TRUE(val.hasValue());
  const auto on_table = remoteImage(6), on_sofa = remoteImage(7);
  ValidationRequest req;
  req.box = {40, 40, 60, 60};
  req.decomposition = remoteOn("table");
  const int n = 4000;
  int rejected = 0, accepted = 0;
  req.image.labels = {on_table.data(), 100, 100};
  for (int i = 0; i < n; ++i) rejected += !val->validate(req)->confirmed();
  req.image.labels = {on_sofa.data(), 100, 100};
  for (int i = 0; i < n; ++i) accepted += val->validate(req)->confirmed();
  EXPECT_NEAR(static_cast<double>(rejected) / n, 0.2, 0.02);
  EXPECT_NEAR(static_cast<double>(accepted) / n, 0.1, 0.015);
}

TEST(SimValidator, RejectsBadRequests) {
  const Scene s = testing::makeTwoRemotesRoom();
  auto val = SimValidator::create(s, SimValidatorConfig{});
  ASSERT_TRUE(val.hasValue());
  ValidationRequest req;
  req.decomposition = remoteOn("table");
  req.box = {40, 40, 60, 60};
  EXPECT_EQ(val->validate(req).status().code(), ErrorCode::kInvalidArgument);  // no labels
  const auto img = remoteImage(6);
  req.image.labels = {img.data(), 100, 100};
  req.box = {50, 50, 50, 60};
  EXPECT_EQ(val->validate(req).status().code(), ErrorCode::kInvalidArgument);  // empty box
  req.box = {200, 200, 300, 300};
  EXPECT_EQ(val->validate(req).status().code(), ErrorCode::kInvalidArgument);  // outside
  SimValidatorConfig c;
  c.false_accept_rate = -0.1;
  EXPECT_EQ(SimValidator::create(s, c).status().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav::sim
