#pragma once
/// @file scene_relations.hpp
/// SIMULATION ONLY. Does "instance X <relation> <target phrase>" hold in a simulated scene?
/// Shared by the episode generator (to make instructions unambiguous) and the simulated validator.
///
/// Relation words: "on"/"on top of" -> on; "in"/"inside" -> a room (target is a room word) or
/// inside a piece of furniture; "next to"/"beside"/"by" -> next to; "near"/"close to"/"at" -> near
/// (also true for next to, on, inside, under); "under"/"below"/"beneath" -> under;
/// "not in"/"not on"/"not near"/"far from" negate; "outside (of)" is "not in". Targets are category
/// words (synonyms and fine-grained names map to their category) or room words.

#include <optional>
#include <string_view>

#include "divnav/sim/scene.hpp"

namespace divnav::sim {

/// A parsed relation phrase.
struct RelationQuery {
  RelationType type = RelationType::kNear;
  bool negated = false;
};

/// Parses a relation phrase; nullopt if unknown.
std::optional<RelationQuery> parseRelation(std::string_view phrase);

/// True if the relation holds between x and some instance (or room) named by target_text.
/// nullopt if the relation or the target is not understood.
std::optional<bool> relationHolds(const Scene& scene, const Instance& x, std::string_view relation,
                                  std::string_view target_text);

}  // namespace divnav::sim
