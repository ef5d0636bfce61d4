#pragma once
/// @file scene_generator.hpp
/// SIMULATION ONLY. Procedural multi-room houses from a seed.
///
/// Layout: a hallway along x with 2-3 rooms on each side (4-6 rooms besides the hallway, always a
/// living room, kitchen, bathroom and bedroom), one doorway from every room to the hallway and
/// sometimes one between neighbours. Furniture per room type is placed against walls or in the
/// middle, never in front of a doorway; small objects are placed on, inside, under or next to
/// furniture, and every placement is recorded as a relation. The same seed and config give the same
/// scene on every platform (sim_random.hpp).

#include <cstdint>

#include "divnav/core/status.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::sim {

struct SceneGeneratorConfig {
  double wall_height_m = 2.5;
  double wall_thickness_m = 0.1;
  double door_width_m = 0.9;
  double door_height_m = 2.1;
  int min_rooms = 4;  ///< Rooms besides the hallway, in [4, 6].
  int max_rooms = 6;
  double next_to_gap_m = 0.25;  ///< Footprint gap up to which two instances are "next to".
  double near_gap_m = 1.0;      ///< Footprint gap up to which an instance is "near" furniture.

  /// ok, or which value is out of range.
  Status validate() const;
};

/// Generates a house. Deterministic in (seed, config). Errors only for an invalid config.
Expected<Scene> generateScene(std::uint64_t seed, const SceneGeneratorConfig& config = {});

}  // namespace divnav::sim
