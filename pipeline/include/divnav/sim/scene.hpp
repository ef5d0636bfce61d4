#pragma once
/// @file scene.hpp
/// SIMULATION ONLY. A simulated house: rooms, doors and instances (walls, floors, ceilings,
/// furniture, small objects) made of axis-aligned boxes, with attributes and recorded relations.
///
/// World frame W: x and y on the floor, z up, floor at z = 0, metres. Instance ids are 1..N and
/// instance `id` is `instances[id - 1]` (0 means "no instance" in label images).
/// The JSON file format is documented in docs/simulator.md ("divnav-sim-scene", version 1).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/sim/vocabulary.hpp"

namespace divnav::sim {

/// Axis-aligned box in the world frame, metres. Valid when min_m <= max_m component-wise.
struct Box {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();

  Eigen::Vector3d centre() const { return 0.5 * (min_m + max_m); }
  Eigen::Vector3d size() const { return max_m - min_m; }
  /// Euclidean distance from p to the box (0 inside).
  double distanceTo(const Eigen::Vector3d& p) const;
  /// Horizontal (xy) gap between two boxes' footprints, 0 if they overlap.
  double footprintGap(const Box& other) const;
  /// Area of the xy overlap of the two footprints, m^2.
  double footprintOverlap(const Box& other) const;
  /// Smallest box containing both.
  Box merged(const Box& other) const;
};

enum class RelationType { kOn, kIn, kInside, kNextTo, kNear, kUnder };
const char* relationTypeName(RelationType type) noexcept;
std::optional<RelationType> relationTypeFromName(std::string_view name);

/// A recorded relation "this instance <type> target". `kIn` relates an instance to a room
/// (target_room >= 0, target_id = 0); every other type relates it to another instance
/// (target_id > 0, target_room = -1).
struct Relation {
  RelationType type = RelationType::kNear;
  std::uint32_t target_id = 0;
  int target_room = -1;
};

struct Attributes {
  std::string colour;     ///< One of colourWords() or "".
  std::string material;   ///< One of materialWords() or "".
  std::string size;       ///< One of sizeWords() or "".
  std::string fine_name;  ///< Fine-grained name ("mantel clock") or "".
};

struct Instance {
  std::uint32_t id = 0;
  std::string category;  ///< Canonical category name (vocabulary.hpp).
  InstanceKind kind = InstanceKind::kObject;
  Attributes attributes;
  std::vector<Box> parts;  ///< One or more boxes (a table = top + legs). Never empty.
  Box bounds;              ///< Union of parts (derived, not stored in the file).
  int room_id = -1;        ///< Room it is in, -1 if none.
  std::vector<Relation> relations;

  bool hasRelation(RelationType type, std::uint32_t target_id) const;
};

struct Room {
  int id = 0;  ///< Index into Scene::rooms.
  RoomType type = RoomType::kHallway;
  double x_min_m = 0.0;
  double y_min_m = 0.0;
  double x_max_m = 0.0;
  double y_max_m = 0.0;
  bool contains(double x_m, double y_m) const {
    return x_m >= x_min_m && x_m <= x_max_m && y_m >= y_min_m && y_m <= y_max_m;
  }
};

/// A doorway: a gap in the walls between two rooms (no door leaf is modelled).
struct Door {
  int room_a = -1;
  int room_b = -1;
  Box opening;
};

struct Scene {
  std::uint64_t seed = 0;  ///< Generator seed (0 for hand-made scenes).
  double wall_height_m = 2.5;
  std::vector<Room> rooms;
  std::vector<Door> doors;
  std::vector<Instance> instances;  ///< instances[i].id == i + 1.

  /// The instance with this id, or nullptr (0 or out of range).
  const Instance* findInstance(std::uint32_t id) const noexcept {
    return id == 0 || id > instances.size() ? nullptr : &instances[id - 1];
  }
  /// The room containing (x, y), or nullptr. Rooms share walls: the first match wins.
  const Room* roomAt(double x_m, double y_m) const noexcept;
  /// Bounding box of every instance.
  Box bounds() const;
  /// Recomputes every instance's `bounds` from its parts.
  void updateBounds();
  /// Appends an instance (assigns id = size + 1, computes bounds) and returns its id.
  std::uint32_t addInstance(Instance instance);

  /// ok, or what is inconsistent: ids, empty/inverted/non-finite parts, unknown rooms or relation
  /// targets. Loading runs it.
  Status validate() const;
};

/// The scene as JSON text (format "divnav-sim-scene" v1, "simulated": true).
std::string sceneToJson(const Scene& scene, int indent = 1);
/// Parses and validates JSON text; kParse / kInvalidArgument with the reason on failure.
Expected<Scene> sceneFromJson(std::string_view text);
Status saveScene(const Scene& scene, const std::string& path);
Expected<Scene> loadScene(const std::string& path);

}  // namespace divnav::sim
