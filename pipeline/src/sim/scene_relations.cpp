// SIMULATION ONLY: relation checks on simulated scenes.
#include "divnav/sim/scene_relations.hpp"

#include <string>

#include "divnav/sim/vocabulary.hpp"

namespace divnav::sim {

std::optional<RelationQuery> parseRelation(std::string_view phrase) {
  const auto words = tokenizeWords(phrase);
  std::string norm;
  for (const auto& w : words) norm += (norm.empty() ? "" : " ") + w;
  RelationQuery q;
  if (norm.rfind("not ", 0) == 0) {
    q.negated = true;
    norm = norm.substr(4);
  }
  if (norm == "outside" || norm == "outside of") {  // "the chair outside the kitchen"
    q.type = RelationType::kInside;
    q.negated = !q.negated;
    return q;
  }
  if (norm == "away from") {  // "the cup away from the sink": not near
    q.type = RelationType::kNear;
    q.negated = !q.negated;
    return q;
  }
  if (norm == "far from" || norm == "far away from") {  // a distance, not "not near"
    q.type = RelationType::kNear;
    q.far = true;
    return q;
  }
  if (norm == "on" || norm == "on top of" || norm == "atop") {
    q.type = RelationType::kOn;
  } else if (norm == "in" || norm == "inside" || norm == "inside of" || norm == "within") {
    q.type = RelationType::kInside;  // becomes kIn for room targets
  } else if (norm == "next to" || norm == "beside" || norm == "by") {
    q.type = RelationType::kNextTo;
  } else if (norm == "near" || norm == "close to" || norm == "at" || norm == "around") {
    q.type = RelationType::kNear;
  } else if (norm == "under" || norm == "below" || norm == "beneath" || norm == "underneath") {
    q.type = RelationType::kUnder;
  } else {
    return std::nullopt;
  }
  return q;
}

std::optional<bool> relationHolds(const Scene& scene, const Instance& x, std::string_view relation,
                                  std::string_view target_text) {
  const auto q = parseRelation(relation);
  if (!q) return std::nullopt;
  const auto room = roomTypeFromText(target_text);
  const std::string category = room ? std::string() : canonicalCategory(target_text);
  if (!room && category.empty()) return std::nullopt;
  bool holds = false;
  if (q->far) {
    // Far from every instance of the category (every room of the type); none at all: far.
    holds = true;
    if (room) {
      for (const Room& r : scene.rooms) {
        if (r.type != *room) continue;
        const Box footprint{{r.x_min_m, r.y_min_m, 0.0}, {r.x_max_m, r.y_max_m, 0.0}};
        if (x.bounds.footprintGap(footprint) < kFarFromMinGapM) holds = false;
      }
    } else {
      for (const Instance& t : scene.instances) {
        if (t.category != category || t.id == x.id) continue;
        if (x.bounds.footprintGap(t.bounds) < kFarFromMinGapM) holds = false;
      }
    }
  } else if (room) {
    // Rooms: "in", or "near" (being in it counts).
    if (q->type != RelationType::kInside && q->type != RelationType::kNear) return std::nullopt;
    holds = x.room_id >= 0 && scene.rooms[static_cast<std::size_t>(x.room_id)].type == *room;
  } else {
    for (const Relation& r : x.relations) {
      if (r.type == RelationType::kIn) continue;
      const Instance* t = scene.findInstance(r.target_id);
      if (t == nullptr || t->category != category) continue;
      const bool match = r.type == q->type ||
                         (q->type == RelationType::kNear &&
                          (r.type == RelationType::kNextTo || r.type == RelationType::kOn ||
                           r.type == RelationType::kInside || r.type == RelationType::kUnder));
      if (match) {
        holds = true;
        break;
      }
    }
    // Proximity is symmetric: also accept relations recorded from the other side.
    if (!holds && (q->type == RelationType::kNear || q->type == RelationType::kNextTo)) {
      for (const Instance& t : scene.instances) {
        if (t.category != category || t.id == x.id) continue;
        for (const Relation& r : t.relations) {
          if (r.target_id != x.id || r.type == RelationType::kIn) continue;
          if (r.type == q->type || q->type == RelationType::kNear) holds = true;
        }
        if (holds) break;
      }
    }
  }
  return q->negated ? !holds : holds;
}

}  // namespace divnav::sim
