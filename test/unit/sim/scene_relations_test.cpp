// SIMULATION ONLY: relation phrases on hand-made scenes ("away from", "far from" at 3 m).
#include "divnav/sim/scene_relations.hpp"

#include <gtest/gtest.h>

#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

using testing::addBox;

bool holds(const Scene& s, std::uint32_t id, const char* relation, const char* target) {
  const auto h = relationHolds(s, s.instances[id - 1], relation, target);
  EXPECT_TRUE(h.has_value()) << relation << " " << target;
  return h.value_or(false);
}

TEST(SceneRelations, ParsesAwayFromAndFarFrom) {
  const auto away = parseRelation("away from");
  ASSERT_TRUE(away.has_value());
  EXPECT_EQ(away->type, RelationType::kNear);
  EXPECT_TRUE(away->negated);
  EXPECT_FALSE(away->far);
  const auto not_away = parseRelation("not away from");
  ASSERT_TRUE(not_away.has_value());
  EXPECT_FALSE(not_away->negated);  // "not away from" is near
  for (const char* phrase : {"far from", "far away from"}) {
    const auto far = parseRelation(phrase);
    ASSERT_TRUE(far.has_value()) << phrase;
    EXPECT_TRUE(far->far) << phrase;
    EXPECT_FALSE(far->negated) << phrase;
  }
  const auto not_far = parseRelation("not far from");
  ASSERT_TRUE(not_far.has_value());
  EXPECT_TRUE(not_far->far);
  EXPECT_TRUE(not_far->negated);
  const auto not_near = parseRelation("not near");
  ASSERT_TRUE(not_near.has_value());
  EXPECT_TRUE(not_near->negated);
  EXPECT_FALSE(not_near->far);
  EXPECT_DOUBLE_EQ(kFarFromMinGapM, 3.0);
}

TEST(SceneRelations, AwayFromIsNotNear) {
  Scene s = testing::makeEmptyRoom();  // living room [0, 6] x [0, 4]
  const auto sofa = addBox(s, "sofa", InstanceKind::kFurniture, {4.0, 1.5, 0.0}, {5.5, 2.4, 0.45});
  const auto near_chair =
      addBox(s, "chair", InstanceKind::kFurniture, {3.0, 1.5, 0.0}, {3.5, 2.0, 0.9});
  const auto other_chair =
      addBox(s, "chair", InstanceKind::kFurniture, {0.5, 0.5, 0.0}, {1.0, 1.0, 0.9});
  s.instances[near_chair - 1].relations.push_back({RelationType::kNear, sofa, -1});
  for (const char* relation : {"away from", "not near"}) {
    EXPECT_FALSE(holds(s, near_chair, relation, "sofa")) << relation;
    EXPECT_TRUE(holds(s, other_chair, relation, "sofa")) << relation;
    EXPECT_TRUE(holds(s, other_chair, relation, "couch")) << relation;  // synonym
  }
  EXPECT_TRUE(holds(s, near_chair, "not away from", "sofa"));
  EXPECT_TRUE(holds(s, near_chair, "near", "sofa"));
  // Proximity is symmetric: the sofa is near the chair too, so it is not away from it.
  EXPECT_FALSE(holds(s, sofa, "away from", "chair"));
}

TEST(SceneRelations, FarFromMeansAFootprintGapOfAtLeastThreeMetres) {
  Scene s = testing::makeEmptyRoom();
  // A bed with its footprint over x in [5, 5.9], y in [0.1, 1].
  addBox(s, "bed", InstanceKind::kFurniture, {5.0, 0.1, 0.0}, {5.9, 1.0, 0.5});
  const auto at_3 = addBox(s, "chair", InstanceKind::kFurniture, {1.5, 0.2, 0.0}, {2.0, 0.7, 0.9});
  const auto at_2_9 =
      addBox(s, "lamp", InstanceKind::kObject, {1.6, 0.2, 0.0}, {2.1, 0.7, 1.2});  // gap 2.9
  const auto diagonal =
      addBox(s, "cup", InstanceKind::kObject, {0.5, 3.0, 0.0}, {0.8, 3.2, 0.1});  // dx 4.2, dy 2
  const auto close_in_y =
      addBox(s, "plant", InstanceKind::kObject, {5.2, 2.5, 0.0}, {5.5, 2.8, 0.6});  // dy 1.5
  EXPECT_DOUBLE_EQ(s.instances[at_3 - 1].bounds.footprintGap(s.instances[4 - 1].bounds), 3.0);
  EXPECT_TRUE(holds(s, at_3, "far from", "bed"));  // exactly 3 m: far
  EXPECT_FALSE(holds(s, at_3, "not far from", "bed"));
  EXPECT_FALSE(holds(s, at_2_9, "far from", "bed"));
  EXPECT_TRUE(holds(s, at_2_9, "not far from", "bed"));
  EXPECT_TRUE(holds(s, diagonal, "far away from", "bed"));
  // Not a negation of near: no near relation is recorded, yet 1.5 m is not far.
  EXPECT_TRUE(holds(s, close_in_y, "not near", "bed"));
  EXPECT_FALSE(holds(s, close_in_y, "far from", "bed"));
  // Far from every bed: a second bed next to the chair makes it not far from "the bed".
  EXPECT_TRUE(holds(s, diagonal, "far from", "bed"));
  addBox(s, "bed", InstanceKind::kFurniture, {0.1, 2.0, 0.0}, {1.0, 2.9, 0.5});
  EXPECT_FALSE(holds(s, diagonal, "far from", "bed"));
  EXPECT_FALSE(holds(s, at_3, "far from", "bed"));
  // Nothing of the category in the house: nothing to be near.
  EXPECT_TRUE(holds(s, at_3, "far from", "bathtub"));
  // An instance is not measured against itself.
  EXPECT_TRUE(holds(s, at_3, "far from", "chair"));
}

TEST(SceneRelations, FarFromARoomMeasuresToItsFloorPlan) {
  Scene s = testing::makeEmptyRoom();  // living room [0, 6] x [0, 4]
  Room kitchen;
  kitchen.id = 1;
  kitchen.type = RoomType::kKitchen;
  kitchen.x_min_m = 6.0;
  kitchen.y_min_m = 0.0;
  kitchen.x_max_m = 9.0;
  kitchen.y_max_m = 4.0;
  s.rooms.push_back(kitchen);
  const auto far_chair =
      addBox(s, "chair", InstanceKind::kFurniture, {0.5, 0.5, 0.0}, {1.0, 1.0, 0.9});
  const auto near_chair =
      addBox(s, "chair", InstanceKind::kFurniture, {4.0, 0.5, 0.0}, {4.5, 1.0, 0.9});
  EXPECT_TRUE(holds(s, far_chair, "far from", "kitchen"));
  EXPECT_FALSE(holds(s, near_chair, "far from", "kitchen"));     // 1.5 m from the kitchen
  EXPECT_FALSE(holds(s, far_chair, "far from", "living room"));  // inside it
  EXPECT_TRUE(holds(s, near_chair, "not far from", "kitchen"));
  // Unchanged: "not in" and "outside" are about containment.
  EXPECT_TRUE(holds(s, near_chair, "not in", "kitchen"));
  EXPECT_FALSE(holds(s, near_chair, "outside", "living room"));
}

}  // namespace
}  // namespace divnav::sim
