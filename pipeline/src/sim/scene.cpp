// SIMULATION ONLY: simulated scene types and their JSON file format.
#include "divnav/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace divnav::sim {

using nlohmann::json;

double Box::distanceTo(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = (min_m - p).cwiseMax(p - max_m).cwiseMax(Eigen::Vector3d::Zero());
  return d.norm();
}

double Box::footprintGap(const Box& other) const {
  const double dx = std::max({0.0, other.min_m.x() - max_m.x(), min_m.x() - other.max_m.x()});
  const double dy = std::max({0.0, other.min_m.y() - max_m.y(), min_m.y() - other.max_m.y()});
  return std::hypot(dx, dy);
}

double Box::footprintOverlap(const Box& other) const {
  const double ox = std::min(max_m.x(), other.max_m.x()) - std::max(min_m.x(), other.min_m.x());
  const double oy = std::min(max_m.y(), other.max_m.y()) - std::max(min_m.y(), other.min_m.y());
  return ox > 0.0 && oy > 0.0 ? ox * oy : 0.0;
}

Box Box::merged(const Box& other) const {
  return {min_m.cwiseMin(other.min_m), max_m.cwiseMax(other.max_m)};
}

const char* relationTypeName(RelationType type) noexcept {
  switch (type) {
    case RelationType::kOn:
      return "on";
    case RelationType::kIn:
      return "in";
    case RelationType::kInside:
      return "inside";
    case RelationType::kNextTo:
      return "next to";
    case RelationType::kNear:
      return "near";
    case RelationType::kUnder:
      return "under";
  }
  return "unknown";
}

std::optional<RelationType> relationTypeFromName(std::string_view name) {
  for (const auto t : {RelationType::kOn, RelationType::kIn, RelationType::kInside,
                       RelationType::kNextTo, RelationType::kNear, RelationType::kUnder}) {
    if (name == relationTypeName(t)) return t;
  }
  return std::nullopt;
}

bool Instance::hasRelation(RelationType type, std::uint32_t target) const {
  return std::any_of(relations.begin(), relations.end(),
                     [&](const Relation& r) { return r.type == type && r.target_id == target; });
}

const Room* Scene::roomAt(double x_m, double y_m) const noexcept {
  for (const auto& r : rooms) {
    if (r.contains(x_m, y_m)) return &r;
  }
  return nullptr;
}

Box Scene::bounds() const {
  if (instances.empty()) return {};
  Box b = instances.front().bounds;
  for (const auto& inst : instances) b = b.merged(inst.bounds);
  return b;
}

void Scene::updateBounds() {
  for (auto& inst : instances) {
    if (inst.parts.empty()) continue;
    inst.bounds = inst.parts.front();
    for (const auto& p : inst.parts) inst.bounds = inst.bounds.merged(p);
  }
}

std::uint32_t Scene::addInstance(Instance instance) {
  instance.id = static_cast<std::uint32_t>(instances.size() + 1);
  if (!instance.parts.empty()) {
    instance.bounds = instance.parts.front();
    for (const auto& p : instance.parts) instance.bounds = instance.bounds.merged(p);
  }
  instances.push_back(std::move(instance));
  return instances.back().id;
}

Status Scene::validate() const {
  if (!std::isfinite(wall_height_m) || wall_height_m <= 0.0) {
    return {ErrorCode::kInvalidArgument, "scene wall_height_m must be finite and positive"};
  }
  const int n_rooms = static_cast<int>(rooms.size());
  for (int i = 0; i < n_rooms; ++i) {
    const Room& r = rooms[static_cast<std::size_t>(i)];
    if (r.id != i) {
      return {ErrorCode::kInvalidArgument, "room at index " + std::to_string(i) + " has id " +
                                               std::to_string(r.id) + " (ids must be 0..n-1)"};
    }
    if (!(r.x_min_m < r.x_max_m && r.y_min_m < r.y_max_m)) {
      return {ErrorCode::kInvalidArgument, "room " + std::to_string(i) + " has an empty extent"};
    }
  }
  for (const auto& d : doors) {
    if (d.room_a < 0 || d.room_a >= n_rooms || d.room_b < 0 || d.room_b >= n_rooms) {
      return {ErrorCode::kInvalidArgument, "a door refers to a room that does not exist"};
    }
  }
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const Instance& inst = instances[i];
    const std::string where = "instance " + std::to_string(i + 1);
    if (inst.id != i + 1) {
      return {ErrorCode::kInvalidArgument,
              where + " has id " + std::to_string(inst.id) + " (ids must be 1..n in order)"};
    }
    if (inst.category.empty()) return {ErrorCode::kInvalidArgument, where + " has no category"};
    if (inst.parts.empty()) return {ErrorCode::kInvalidArgument, where + " has no parts"};
    for (const auto& p : inst.parts) {
      if (!p.min_m.allFinite() || !p.max_m.allFinite()) {
        return {ErrorCode::kNonFinite, where + " has a part with NaN or infinite corners"};
      }
      if ((p.max_m.array() < p.min_m.array()).any()) {
        return {ErrorCode::kInvalidArgument, where + " has a part with max < min"};
      }
    }
    if (inst.room_id < -1 || inst.room_id >= n_rooms) {
      return {ErrorCode::kInvalidArgument,
              where + " is in room " + std::to_string(inst.room_id) + " which does not exist"};
    }
    for (const auto& rel : inst.relations) {
      if (rel.type == RelationType::kIn) {
        if (rel.target_room < 0 || rel.target_room >= n_rooms) {
          return {ErrorCode::kInvalidArgument, where + " has an 'in' relation to a missing room"};
        }
      } else if (rel.target_id == 0 || rel.target_id > instances.size() ||
                 rel.target_id == inst.id) {
        return {ErrorCode::kInvalidArgument, where + " has a '" + relationTypeName(rel.type) +
                                                 "' relation to a missing instance " +
                                                 std::to_string(rel.target_id)};
      }
    }
  }
  return Status::ok();
}

namespace {

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d readVec3(const json& j) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error("expected an array of 3 numbers");
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

json boxJson(const Box& b) { return json{{"min_m", vec3(b.min_m)}, {"max_m", vec3(b.max_m)}}; }
Box readBox(const json& j) { return {readVec3(j.at("min_m")), readVec3(j.at("max_m"))}; }

}  // namespace

std::string sceneToJson(const Scene& scene, int indent) {
  json j;
  j["format"] = "divnav-sim-scene";
  j["version"] = 1;
  j["simulated"] = true;
  j["seed"] = scene.seed;
  j["wall_height_m"] = scene.wall_height_m;
  json rooms = json::array();
  for (const auto& r : scene.rooms) {
    rooms.push_back({{"id", r.id},
                     {"type", roomTypeName(r.type)},
                     {"min_xy_m", {r.x_min_m, r.y_min_m}},
                     {"max_xy_m", {r.x_max_m, r.y_max_m}}});
  }
  j["rooms"] = rooms;
  json doors = json::array();
  for (const auto& d : scene.doors) {
    json dj = boxJson(d.opening);
    dj["rooms"] = {d.room_a, d.room_b};
    doors.push_back(dj);
  }
  j["doors"] = doors;
  json instances = json::array();
  for (const auto& inst : scene.instances) {
    json ij;
    ij["id"] = inst.id;
    ij["category"] = inst.category;
    ij["kind"] = instanceKindName(inst.kind);
    ij["room"] = inst.room_id;
    ij["attributes"] = {{"colour", inst.attributes.colour},
                        {"material", inst.attributes.material},
                        {"size", inst.attributes.size},
                        {"fine_name", inst.attributes.fine_name}};
    json parts = json::array();
    for (const auto& p : inst.parts) parts.push_back(boxJson(p));
    ij["parts"] = parts;
    json rels = json::array();
    for (const auto& r : inst.relations) {
      if (r.type == RelationType::kIn) {
        rels.push_back({{"type", relationTypeName(r.type)}, {"room", r.target_room}});
      } else {
        rels.push_back({{"type", relationTypeName(r.type)}, {"target", r.target_id}});
      }
    }
    ij["relations"] = rels;
    instances.push_back(ij);
  }
  j["instances"] = instances;
  return j.dump(indent);
}

Expected<Scene> sceneFromJson(std::string_view text) {
  Scene scene;
  try {
    const json j = json::parse(text);
    if (j.value("format", std::string()) != "divnav-sim-scene") {
      return Status{ErrorCode::kParse,
                    "not a simulated scene: \"format\" must be \"divnav-sim-scene\""};
    }
    if (j.value("version", 0) != 1) {
      return Status{ErrorCode::kParse, "unsupported scene version (this build reads version 1)"};
    }
    scene.seed = j.value("seed", std::uint64_t{0});
    scene.wall_height_m = j.at("wall_height_m").get<double>();
    for (const auto& rj : j.at("rooms")) {
      Room r;
      r.id = rj.at("id").get<int>();
      const auto type = roomTypeFromText(rj.at("type").get<std::string>());
      if (!type) {
        return Status{ErrorCode::kParse,
                      "unknown room type \"" + rj.at("type").get<std::string>() + "\""};
      }
      r.type = *type;
      r.x_min_m = rj.at("min_xy_m").at(0).get<double>();
      r.y_min_m = rj.at("min_xy_m").at(1).get<double>();
      r.x_max_m = rj.at("max_xy_m").at(0).get<double>();
      r.y_max_m = rj.at("max_xy_m").at(1).get<double>();
      scene.rooms.push_back(r);
    }
    for (const auto& dj : j.at("doors")) {
      Door d;
      d.opening = readBox(dj);
      d.room_a = dj.at("rooms").at(0).get<int>();
      d.room_b = dj.at("rooms").at(1).get<int>();
      scene.doors.push_back(d);
    }
    for (const auto& ij : j.at("instances")) {
      Instance inst;
      inst.id = ij.at("id").get<std::uint32_t>();
      inst.category = ij.at("category").get<std::string>();
      const auto kind = instanceKindFromName(ij.at("kind").get<std::string>());
      if (!kind) {
        return Status{ErrorCode::kParse,
                      "unknown instance kind \"" + ij.at("kind").get<std::string>() + "\""};
      }
      inst.kind = *kind;
      inst.room_id = ij.at("room").get<int>();
      const json& a = ij.at("attributes");
      inst.attributes.colour = a.value("colour", std::string());
      inst.attributes.material = a.value("material", std::string());
      inst.attributes.size = a.value("size", std::string());
      inst.attributes.fine_name = a.value("fine_name", std::string());
      for (const auto& pj : ij.at("parts")) inst.parts.push_back(readBox(pj));
      for (const auto& rj : ij.at("relations")) {
        const auto type = relationTypeFromName(rj.at("type").get<std::string>());
        if (!type) {
          return Status{ErrorCode::kParse,
                        "unknown relation \"" + rj.at("type").get<std::string>() + "\""};
        }
        Relation rel;
        rel.type = *type;
        if (rel.type == RelationType::kIn) {
          rel.target_room = rj.at("room").get<int>();
        } else {
          rel.target_id = rj.at("target").get<std::uint32_t>();
        }
        inst.relations.push_back(rel);
      }
      scene.instances.push_back(std::move(inst));
    }
  } catch (const std::exception& e) {
    return Status{ErrorCode::kParse, std::string("scene JSON: ") + e.what()};
  }
  scene.updateBounds();
  if (Status s = scene.validate(); !s) return s;
  return scene;
}

Status saveScene(const Scene& scene, const std::string& path) {
  std::ofstream out(path);
  if (!out) return {ErrorCode::kIo, "cannot open \"" + path + "\" for writing"};
  out << sceneToJson(scene) << '\n';
  if (!out) return {ErrorCode::kIo, "failed writing \"" + path + "\""};
  return Status::ok();
}

Expected<Scene> loadScene(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status{ErrorCode::kIo, "cannot open scene file \"" + path + "\""};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return sceneFromJson(buffer.str());
}

}  // namespace divnav::sim
