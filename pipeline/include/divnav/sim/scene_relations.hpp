#pragma once
/// @file scene_relations.hpp
/// SIMULATION ONLY. Does "instance X <relation> <target phrase>" hold in a simulated scene?
/// Shared by the episode generator (to make instructions unambiguous) and the simulated validator.
///
/// Relation words: "on"/"on top of" -> on; "in"/"inside" -> a room (target is a room word) or
/// inside a piece of furniture; "next to"/"beside"/"by" -> next to; "near"/"close to"/"at" -> near
/// (also true for next to, on, inside, under); "under"/"below"/"beneath" -> under;
/// "not in"/"not on"/"not near" negate; "outside (of)" is "not in"; "away from" is "not near".
/// "far from"/"far away from" is geometric, not a negation: the xy gap between X's footprint and
/// that of every instance of the target category (every room of the target type) is at least
/// kFarFromMinGapM ("not far from": some gap is smaller). Targets are category words (synonyms and
/// fine-grained names map to their category) or room words.

#include <optional>
#include <string_view>

#include "divnav/sim/scene.hpp"

namespace divnav::sim {

/// "far from X" holds when the footprint (xy box) gap to every X is >= this, metres. The same 3 m
/// as the map's default saturation distance of "far from" (RelationOperatorConfig).
inline constexpr double kFarFromMinGapM = 3.0;

/// A parsed relation phrase.
struct RelationQuery {
  RelationType type = RelationType::kNear;
  bool negated = false;
  bool far = false;  ///< "far from": footprint gap >= kFarFromMinGapM to every target (type kNear).
};

/// Parses a relation phrase; nullopt if unknown.
std::optional<RelationQuery> parseRelation(std::string_view phrase);

/// True if the relation holds between x and some instance (or room) named by target_text.
/// nullopt if the relation or the target is not understood.
std::optional<bool> relationHolds(const Scene& scene, const Instance& x, std::string_view relation,
                                  std::string_view target_text);

}  // namespace divnav::sim
