#pragma once
// SIMULATION ONLY: header-only helpers for the sim / encode / detect / decompose / validate stage
// tests (test_graph globs *_test.cpp only, so this has no .cpp).

#include <Eigen/Core>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/perception/text_encoder.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::graph::testing {

inline std::uint32_t addBox(sim::Scene& scene, const std::string& category, sim::InstanceKind kind,
                            const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m,
                            int room = 0) {
  sim::Instance inst;
  inst.category = category;
  inst.kind = kind;
  inst.room_id = room;
  inst.parts = {sim::Box{min_m, max_m}};
  if (kind != sim::InstanceKind::kStructure) {
    inst.relations.push_back({sim::RelationType::kIn, 0, room});
  }
  return scene.addInstance(inst);
}

/// One 6 x 4 m living room, x in [0, 6], y in [0, 4]. Ids: 1 floor, 2 ceiling, 3 walls (0.05 m).
inline sim::Scene makeEmptyRoom() {
  sim::Scene s;
  s.wall_height_m = 2.5;
  sim::Room r;
  r.id = 0;
  r.type = sim::RoomType::kLivingRoom;
  r.x_min_m = 0.0;
  r.y_min_m = 0.0;
  r.x_max_m = 6.0;
  r.y_max_m = 4.0;
  s.rooms.push_back(r);
  addBox(s, "floor", sim::InstanceKind::kStructure, {0, 0, -0.05}, {6, 4, 0});
  addBox(s, "ceiling", sim::InstanceKind::kStructure, {0, 0, 2.5}, {6, 4, 2.55});
  sim::Instance wall;
  wall.category = "wall";
  wall.kind = sim::InstanceKind::kStructure;
  wall.room_id = 0;
  const double t = 0.05;
  wall.parts = {sim::Box{{0, 0, 0}, {6, t, 2.5}}, sim::Box{{0, 4 - t, 0}, {6, 4, 2.5}},
                sim::Box{{0, 0, 0}, {t, 4, 2.5}}, sim::Box{{6 - t, 0, 0}, {6, 4, 2.5}}};
  s.addInstance(wall);
  return s;
}

/// makeEmptyRoom() + table (4) over [1,2]x[1.5,2.5], sofa (5) over [4,5.5]x[1.5,2.4], a remote on
/// the table (6) and a remote on the sofa (7), with their relations.
inline std::shared_ptr<const sim::Scene> makeTwoRemotesRoom() {
  sim::Scene s = makeEmptyRoom();
  const auto table =
      addBox(s, "table", sim::InstanceKind::kFurniture, {1.0, 1.5, 0.0}, {2.0, 2.5, 0.75});
  const auto sofa =
      addBox(s, "sofa", sim::InstanceKind::kFurniture, {4.0, 1.5, 0.0}, {5.5, 2.4, 0.45});
  const auto r1 =
      addBox(s, "remote", sim::InstanceKind::kObject, {1.4, 1.9, 0.75}, {1.6, 2.1, 0.78});
  const auto r2 =
      addBox(s, "remote", sim::InstanceKind::kObject, {4.6, 1.9, 0.45}, {4.8, 2.1, 0.48});
  s.instances[r1 - 1].relations.push_back({sim::RelationType::kOn, table, -1});
  s.instances[r2 - 1].relations.push_back({sim::RelationType::kOn, sofa, -1});
  return std::make_shared<const sim::Scene>(std::move(s));
}

/// Fills a query set message with `texts` embedded by `encoder`.
inline void fillQuerySet(dataflow::QuerySetMsg& msg, std::uint64_t query_id,
                         const std::vector<std::string>& texts, TextEncoder& encoder) {
  msg.query_id = query_id;
  msg.texts = texts;
  msg.embedding_dim = encoder.dim();
  msg.embeddings.assign(texts.size() * static_cast<std::size_t>(encoder.dim()), 0.0f);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    (void)encoder.encode(texts[i], std::span<float>(msg.embeddings.data() + i * encoder.dim(),
                                                    static_cast<std::size_t>(encoder.dim())));
  }
  msg.decomposition.primary = texts.front();
  msg.decomposition.query_set = texts;
}

}  // namespace divnav::graph::testing
