// SIMULATION ONLY: hand-made scenes for the simulator's tests.
#include "sim_test_scenes.hpp"

namespace divnav::sim::testing {

std::uint32_t addBox(Scene& scene, const std::string& category, InstanceKind kind,
                     const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m, int room) {
  Instance inst;
  inst.category = category;
  inst.kind = kind;
  inst.room_id = room;
  inst.parts = {Box{min_m, max_m}};
  if (kind != InstanceKind::kStructure) inst.relations.push_back({RelationType::kIn, 0, room});
  return scene.addInstance(inst);
}

Scene makeEmptyRoom() {
  Scene s;
  s.wall_height_m = 2.5;
  Room r;
  r.id = 0;
  r.type = RoomType::kLivingRoom;
  r.x_min_m = 0.0;
  r.y_min_m = 0.0;
  r.x_max_m = 6.0;
  r.y_max_m = 4.0;
  s.rooms.push_back(r);
  addBox(s, "floor", InstanceKind::kStructure, {0, 0, -0.05}, {6, 4, 0});
  addBox(s, "ceiling", InstanceKind::kStructure, {0, 0, 2.5}, {6, 4, 2.55});
  Instance wall;
  wall.category = "wall";
  wall.kind = InstanceKind::kStructure;
  wall.room_id = 0;
  const double t = 0.05;
  wall.parts = {Box{{0, 0, 0}, {6, t, 2.5}}, Box{{0, 4 - t, 0}, {6, 4, 2.5}},
                Box{{0, 0, 0}, {t, 4, 2.5}}, Box{{6 - t, 0, 0}, {6, 4, 2.5}}};
  s.addInstance(wall);
  return s;
}

Scene makeTwoRemotesRoom() {
  Scene s = makeEmptyRoom();
  const auto table =
      addBox(s, "table", InstanceKind::kFurniture, {1.0, 1.5, 0.0}, {2.0, 2.5, 0.75});
  const auto sofa = addBox(s, "sofa", InstanceKind::kFurniture, {4.0, 1.5, 0.0}, {5.5, 2.4, 0.45});
  const auto r1 = addBox(s, "remote", InstanceKind::kObject, {1.4, 1.9, 0.75}, {1.6, 2.1, 0.78});
  const auto r2 = addBox(s, "remote", InstanceKind::kObject, {4.6, 1.9, 0.45}, {4.8, 2.1, 0.48});
  s.instances[r1 - 1].relations.push_back({RelationType::kOn, table, -1});
  s.instances[r2 - 1].relations.push_back({RelationType::kOn, sofa, -1});
  return s;
}

}  // namespace divnav::sim::testing
