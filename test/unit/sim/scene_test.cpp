// SIMULATION ONLY: procedural houses, relations and the scene file format.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "divnav/sim/scene.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/sim_random.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::sim {
namespace {

Scene generate(std::uint64_t seed) {
  auto s = generateScene(seed);
  EXPECT_TRUE(s.hasValue()) << s.status().toString();
  return s.hasValue() ? std::move(*s) : Scene{};
}

TEST(SimRandom, MappingsAreInRangeAndReproducible) {
  SimRandom a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform01();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_EQ(u, b.uniform01());
    const int k = a.uniformInt(-3, 5);
    EXPECT_EQ(k, b.uniformInt(-3, 5));
    EXPECT_GE(k, -3);
    EXPECT_LE(k, 5);
  }
  // The first word of mt19937_64 seeded with 42 is fixed by the standard's engine definition.
  std::mt19937_64 reference(42);
  EXPECT_EQ(SimRandom(42).nextU64(), reference());
  EXPECT_NE(deriveSeed(1, "a"), deriveSeed(1, "b"));
}

TEST(SceneGenerator, SameSeedSameSceneJson) {
  const std::string a = sceneToJson(generate(7));
  const std::string b = sceneToJson(generate(7));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, sceneToJson(generate(8)));
}

TEST(SceneGenerator, HousesHaveTheRequiredRoomsWallsAndDoors) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Scene s = generate(seed);
    std::set<RoomType> types;
    for (const auto& r : s.rooms) types.insert(r.type);
    EXPECT_TRUE(types.count(RoomType::kHallway) && types.count(RoomType::kKitchen) &&
                types.count(RoomType::kBathroom) && types.count(RoomType::kBedroom) &&
                types.count(RoomType::kLivingRoom))
        << "seed " << seed;
    EXPECT_GE(s.rooms.size(), 5u);
    EXPECT_LE(s.rooms.size(), 7u);
    // Every room but the hallway has a doorway to the hallway (room 0).
    for (const auto& r : s.rooms) {
      if (r.type == RoomType::kHallway) continue;
      bool door = false;
      for (const auto& d : s.doors) door = door || (d.room_a == 0 && d.room_b == r.id);
      EXPECT_TRUE(door) << "seed " << seed << " room " << r.id;
    }
    int objects = 0, furniture = 0;
    for (const auto& inst : s.instances) {
      objects += inst.kind == InstanceKind::kObject;
      furniture += inst.kind == InstanceKind::kFurniture;
      EXPECT_FALSE(inst.parts.empty());
      EXPECT_GE(inst.room_id, 0);
    }
    EXPECT_GE(furniture, 10) << "seed " << seed;
    EXPECT_GE(objects, 20) << "seed " << seed;
  }
}

TEST(SceneGenerator, SameCategoryAppearsInDifferentContexts) {
  // Over a few seeds: two remotes on different furniture, towels in different rooms.
  int remote_pairs = 0, towel_pairs = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = generate(seed);
    std::set<std::string> remote_supports;
    std::set<int> towel_rooms;
    for (const auto& inst : s.instances) {
      if (inst.category == "remote") {
        for (const auto& r : inst.relations) {
          if (r.type == RelationType::kOn)
            remote_supports.insert(s.instances[r.target_id - 1].category);
        }
      }
      if (inst.category == "towel") towel_rooms.insert(inst.room_id);
    }
    remote_pairs += remote_supports.size() >= 2;
    towel_pairs += towel_rooms.size() >= 2;
  }
  EXPECT_GE(remote_pairs, 5);
  EXPECT_GE(towel_pairs, 3);
}

/// Parts of `y` whose top is at z (within tol).
bool restsOnTopOf(const Instance& x, const Instance& y, double tol) {
  for (const Box& p : y.parts) {
    if (std::abs(p.max_m.z() - x.bounds.min_m.z()) > tol) continue;
    const double overlap = x.bounds.footprintOverlap(p);
    const double area = x.bounds.size().x() * x.bounds.size().y();
    if (overlap >= area - 1e-9) return true;  // X's footprint lies on that part
  }
  return false;
}

TEST(SceneGenerator, RecordedRelationsHoldGeometrically) {
  int on = 0, inside = 0, under = 0, next_to = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = generate(seed);
    for (const auto& x : s.instances) {
      for (const auto& r : x.relations) {
        if (r.type == RelationType::kIn) {
          const Room& room = s.rooms[static_cast<std::size_t>(r.target_room)];
          const Eigen::Vector3d c = x.bounds.centre();
          EXPECT_TRUE(room.contains(c.x(), c.y())) << x.category << " #" << x.id;
          continue;
        }
        const Instance& y = s.instances[r.target_id - 1];
        switch (r.type) {
          case RelationType::kOn:
            // X's bottom on a top face of Y, footprint within that face.
            EXPECT_TRUE(restsOnTopOf(x, y, 1e-9)) << x.category << " on " << y.category;
            ++on;
            break;
          case RelationType::kInside:
            // On a board inside Y's bounds.
            EXPECT_TRUE(restsOnTopOf(x, y, 1e-9)) << x.category << " inside " << y.category;
            EXPECT_GE(x.bounds.min_m.x(), y.bounds.min_m.x());
            EXPECT_LE(x.bounds.max_m.x(), y.bounds.max_m.x());
            EXPECT_GE(x.bounds.min_m.y(), y.bounds.min_m.y());
            EXPECT_LE(x.bounds.max_m.y(), y.bounds.max_m.y());
            EXPECT_LT(x.bounds.max_m.z(), y.bounds.max_m.z());
            ++inside;
            break;
          case RelationType::kUnder:
            EXPECT_NEAR(x.bounds.min_m.z(), 0.0, 1e-9);
            EXPECT_NEAR(x.bounds.footprintOverlap(y.bounds),
                        x.bounds.size().x() * x.bounds.size().y(), 1e-9);
            EXPECT_LT(x.bounds.max_m.z(), y.bounds.max_m.z());
            ++under;
            break;
          case RelationType::kNextTo:
            EXPECT_LE(x.bounds.footprintGap(y.bounds), 0.25 + 1e-9);
            EXPECT_EQ(x.room_id, y.room_id);
            ++next_to;
            break;
          case RelationType::kNear:
            EXPECT_LE(x.bounds.footprintGap(y.bounds), 1.0 + 1e-9);
            break;
          case RelationType::kIn:
            break;
        }
      }
    }
  }
  EXPECT_GT(on, 100);
  EXPECT_GT(inside, 10);
  EXPECT_GT(under, 3);
  EXPECT_GT(next_to, 20);
}

TEST(SceneGenerator, FurnitureDoesNotOverlapAndObjectsDoNotPierceOthers) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = generate(seed);
    for (const auto& a : s.instances) {
      if (a.kind == InstanceKind::kStructure || a.category == "rug") continue;
      for (const auto& b : s.instances) {
        if (b.id <= a.id || b.kind == InstanceKind::kStructure || b.category == "rug") continue;
        // No two parts of different instances share volume (touching is fine).
        for (const auto& pa : a.parts) {
          for (const auto& pb : b.parts) {
            const Eigen::Vector3d lo = pa.min_m.cwiseMax(pb.min_m);
            const Eigen::Vector3d hi = pa.max_m.cwiseMin(pb.max_m);
            const bool overlap = ((hi - lo).array() > 1e-9).all();
            EXPECT_FALSE(overlap) << "seed " << seed << ": " << a.category << " #" << a.id
                                  << " and " << b.category << " #" << b.id;
          }
        }
      }
    }
  }
}

TEST(SceneFile, RoundTripIsExact) {
  const Scene s = generate(3);
  const std::string path =
      (std::filesystem::temp_directory_path() / "divnav_sim_scene_roundtrip.json").string();
  ASSERT_TRUE(saveScene(s, path).isOk());
  auto loaded = loadScene(path);
  ASSERT_TRUE(loaded.hasValue()) << loaded.status().toString();
  EXPECT_EQ(sceneToJson(*loaded), sceneToJson(s));
  ASSERT_EQ(loaded->instances.size(), s.instances.size());
  for (std::size_t i = 0; i < s.instances.size(); ++i) {
    EXPECT_EQ(loaded->instances[i].bounds.min_m, s.instances[i].bounds.min_m);
    EXPECT_EQ(loaded->instances[i].bounds.max_m, s.instances[i].bounds.max_m);
  }
  std::remove(path.c_str());
  EXPECT_NE(sceneToJson(s).find("\"simulated\": true"), std::string::npos);
}

TEST(SceneFile, RejectsBadFiles) {
  EXPECT_EQ(sceneFromJson("not json").status().code(), ErrorCode::kParse);
  EXPECT_EQ(sceneFromJson("{\"format\": \"other\"}").status().code(), ErrorCode::kParse);
  const Scene s = testing::makeTwoRemotesRoom();
  std::string text = sceneToJson(s);
  ASSERT_TRUE(sceneFromJson(text).hasValue());
  // A relation to a missing instance.
  std::string bad = text;
  const auto pos = bad.find("\"target\": 4");
  ASSERT_NE(pos, std::string::npos);
  bad.replace(pos, 11, "\"target\": 99");
  EXPECT_EQ(sceneFromJson(bad).status().code(), ErrorCode::kInvalidArgument);
  // An unknown room type.
  bad = text;
  bad.replace(bad.find("living room"), 11, "ballroom");
  EXPECT_EQ(sceneFromJson(bad).status().code(), ErrorCode::kParse);
  EXPECT_EQ(loadScene("/nonexistent/dir/scene.json").status().code(), ErrorCode::kIo);
}

TEST(SceneGenerator, RejectsBadConfig) {
  SceneGeneratorConfig c;
  c.min_rooms = 2;
  EXPECT_EQ(generateScene(1, c).status().code(), ErrorCode::kInvalidArgument);
  c = {};
  c.wall_height_m = NAN;
  EXPECT_EQ(generateScene(1, c).status().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace divnav::sim
