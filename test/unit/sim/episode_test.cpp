// SIMULATION ONLY: MultiON-style episodes.
#include "divnav/sim/episode.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/scene_relations.hpp"

namespace divnav::sim {
namespace {

Scene generate(std::uint64_t seed) {
  auto s = generateScene(seed);
  EXPECT_TRUE(s.hasValue());
  return s.hasValue() ? std::move(*s) : Scene{};
}

TEST(Episodes, SameSeedSameEpisodes) {
  const Scene s = generate(5);
  EpisodeConfig c;
  c.count = 6;
  auto a = generateEpisodes(s, c);
  auto b = generateEpisodes(s, c);
  ASSERT_TRUE(a.hasValue()) << a.status().toString();
  ASSERT_TRUE(b.hasValue());
  EXPECT_EQ(episodesToJson(*a), episodesToJson(*b));
  c.seed = 2;
  EXPECT_NE(episodesToJson(*generateEpisodes(s, c)), episodesToJson(*a));
}

TEST(Episodes, ThreeDistinctReachableTargetsFromAFreeStart) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Scene s = generate(seed);
    EpisodeConfig c;
    c.count = 8;
    auto eps = generateEpisodes(s, c);
    ASSERT_TRUE(eps.hasValue()) << eps.status().toString();
    Agent agent(s, c.agent);
    for (const auto& ep : *eps) {
      EXPECT_TRUE(agent.isFree(ep.start.x_m, ep.start.y_m));
      ASSERT_EQ(ep.targets.size(), 3u);
      std::set<std::uint32_t> ids;
      for (const auto& t : ep.targets) {
        ids.insert(t.instance_id);
        const Instance* inst = s.findInstance(t.instance_id);
        ASSERT_NE(inst, nullptr);
        EXPECT_EQ(inst->category, t.category);
        EXPECT_FALSE(t.instruction.empty());
      }
      EXPECT_EQ(ids.size(), 3u);
    }
  }
}

TEST(Episodes, InstructionsAreUnambiguousAndCoverEveryKind) {
  std::map<InstructionKind, int> kinds;
  int interesting_relations = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Scene s = generate(seed);
    for (const auto& t : enumerateTargets(s)) {
      ++kinds[t.kind];
      const Instance& x = s.instances[t.instance_id - 1];
      std::vector<const Instance*> same;
      for (const auto& y : s.instances) {
        if (y.category == x.category) same.push_back(&y);
      }
      if (t.kind == InstructionKind::kSimple || t.kind == InstructionKind::kDemand) {
        EXPECT_EQ(same.size(), 1u) << t.instruction;
      }
      if (t.kind == InstructionKind::kRelation || t.kind == InstructionKind::kNonProximity ||
          t.kind == InstructionKind::kTwoRelations) {
        int matches = 0;
        for (const Instance* y : same) {
          const auto h = relationHolds(s, *y, t.relation, t.reference);
          ASSERT_TRUE(h.has_value()) << t.instruction;
          bool both = *h;
          if (t.kind == InstructionKind::kTwoRelations) {
            const auto h2 = relationHolds(s, *y, t.relation2, t.reference2);
            ASSERT_TRUE(h2.has_value()) << t.instruction;
            both = both && *h2;
          }
          matches += both;
        }
        EXPECT_EQ(matches, 1) << t.instruction;
        EXPECT_TRUE(*relationHolds(s, x, t.relation, t.reference)) << t.instruction;
        EXPECT_EQ(t.relationCount(), t.kind == InstructionKind::kTwoRelations ? 2 : 1);
        interesting_relations += t.kind == InstructionKind::kRelation && same.size() > 1;
      }
      if (t.kind == InstructionKind::kFineGrained) {
        EXPECT_NE(t.instruction.find(x.attributes.fine_name), std::string::npos);
      }
    }
  }
  for (const auto k : allInstructionKinds()) EXPECT_GT(kinds[k], 0) << instructionKindName(k);
  // "The remote on the coffee table" while another remote lies on the sofa: the interesting case.
  EXPECT_GT(interesting_relations, 10);
}

// Issue 10 acceptance: 1,000 generated episodes (200 houses x 5) draw their targets across every
// kind of the paper's Table II, in random order; the count of each is printed.
TEST(Episodes, AThousandEpisodesContainEveryKind) {
  std::map<InstructionKind, int> count;
  std::map<InstructionKind, int> first_slot;
  std::map<int, int> relations;
  std::set<std::string> distinct_texts;
  int episodes = 0, targets = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const Scene s = generate(seed);
    EpisodeConfig c;
    c.count = 5;
    auto eps = generateEpisodes(s, c);
    ASSERT_TRUE(eps.hasValue()) << "house " << seed << ": " << eps.status().toString();
    for (const auto& ep : *eps) {
      ++episodes;
      for (std::size_t i = 0; i < ep.targets.size(); ++i) {
        const EpisodeTarget& t = ep.targets[i];
        ++count[t.kind];
        ++relations[t.relationCount()];
        if (i == 0) ++first_slot[t.kind];
        distinct_texts.insert(t.instruction);
        ++targets;
      }
    }
  }
  EXPECT_EQ(episodes, 1000);
  std::printf("%d episodes, %d targets, %zu distinct instructions\n", episodes, targets,
              distinct_texts.size());
  for (const auto k : allInstructionKinds()) {
    std::printf("  %-14s %4d targets (%4d in the first slot)\n", instructionKindName(k), count[k],
                first_slot[k]);
    // Every kind, and not rare: the kind is drawn uniformly among those a start can reach.
    EXPECT_GE(count[k], targets / 20) << instructionKindName(k);
    EXPECT_GT(first_slot[k], 0) << instructionKindName(k);  // any kind can come first
  }
  for (const auto& [n, c] : relations) std::printf("  %d relation(s): %d targets\n", n, c);
  EXPECT_GT(relations[2], 0);
  // Phrasings vary: far more distinct texts than a single template per target would give.
  EXPECT_GT(distinct_texts.size(), static_cast<std::size_t>(targets) / 2);
}

TEST(Episodes, KindsCanBeRestricted) {
  const Scene s = generate(3);
  EpisodeConfig c;
  c.count = 4;
  c.kinds = {InstructionKind::kRelation, InstructionKind::kTwoRelations};
  auto eps = generateEpisodes(s, c);
  ASSERT_TRUE(eps.hasValue()) << eps.status().toString();
  for (const auto& ep : *eps) {
    for (const auto& t : ep.targets) {
      EXPECT_TRUE(t.kind == InstructionKind::kRelation || t.kind == InstructionKind::kTwoRelations)
          << t.instruction;
    }
  }
}

TEST(Episodes, JsonRoundTripAndErrors) {
  const Scene s = generate(2);
  auto eps = generateEpisodes(s, EpisodeConfig{});
  ASSERT_TRUE(eps.hasValue());
  const std::string text = episodesToJson(*eps);
  auto back = episodesFromJson(text);
  ASSERT_TRUE(back.hasValue()) << back.status().toString();
  EXPECT_EQ(episodesToJson(*back), text);
  EXPECT_NE(text.find("\"simulated\": true"), std::string::npos);
  EXPECT_EQ(episodesFromJson("{}").status().code(), ErrorCode::kParse);
  EpisodeConfig bad;
  bad.count = 0;
  EXPECT_EQ(generateEpisodes(s, bad).status().code(), ErrorCode::kInvalidArgument);
}

// Opt-in kinds (beyond the paper): never in the default mix, only when EpisodeConfig::kinds names
// them.
TEST(Episodes, OptInKindsAreNotInTheDefaultMix) {
  const auto& all = allInstructionKinds();
  const auto& extended = extendedInstructionKinds();
  EXPECT_EQ(all.size(), 7u);
  ASSERT_EQ(extended.size(), 2u);
  EXPECT_EQ(extended[0], InstructionKind::kNonProximityObject);
  EXPECT_EQ(extended[1], InstructionKind::kUnsatisfiable);
  for (const auto k : extended) {
    EXPECT_EQ(std::find(all.begin(), all.end(), k), all.end()) << instructionKindName(k);
    EXPECT_EQ(instructionKindFromName(instructionKindName(k)), std::optional<InstructionKind>(k));
  }
  EXPECT_STREQ(instructionKindName(InstructionKind::kNonProximityObject), "non_proximity_object");
  EXPECT_STREQ(instructionKindName(InstructionKind::kUnsatisfiable), "unsatisfiable");
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Scene s = generate(seed);
    for (const auto& t : enumerateTargets(s)) {
      EXPECT_EQ(std::find(extended.begin(), extended.end(), t.kind), extended.end());
      EXPECT_TRUE(t.satisfiable);
    }
    EpisodeConfig c;
    c.count = 10;
    auto eps = generateEpisodes(s, c);
    ASSERT_TRUE(eps.hasValue()) << eps.status().toString();
    for (const auto& ep : *eps) {
      for (const auto& t : ep.targets) {
        EXPECT_EQ(std::find(extended.begin(), extended.end(), t.kind), extended.end())
            << t.instruction;
        EXPECT_TRUE(t.satisfiable);
      }
    }
    EXPECT_EQ(episodesToJson(*eps).find("satisfiable"), std::string::npos);
  }
}

/// Instances of the category, structures excluded.
std::vector<const Instance*> instancesOf(const Scene& s, const std::string& category) {
  std::vector<const Instance*> out;
  for (const auto& y : s.instances) {
    if (y.kind != InstanceKind::kStructure && y.category == category) out.push_back(&y);
  }
  return out;
}

bool referenceExists(const Scene& s, const std::string& reference) {
  if (const auto room = roomTypeFromText(reference)) {
    return std::any_of(s.rooms.begin(), s.rooms.end(),
                       [&](const Room& r) { return r.type == *room; });
  }
  return !instancesOf(s, reference).empty();
}

TEST(Episodes, UnsatisfiableTargetsMeetNoInstance) {
  std::map<std::string, int> shapes;  // relation -> targets
  int generated = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scene s = generate(seed);
    EpisodeConfig c;
    c.count = 4;
    c.seed = seed;
    c.kinds = {InstructionKind::kUnsatisfiable};
    auto eps = generateEpisodes(s, c);
    ASSERT_TRUE(eps.hasValue()) << eps.status().toString();
    std::vector<EpisodeTarget> targets;
    for (const auto& ep : *eps) {
      ASSERT_EQ(ep.targets.size(), 3u);
      std::set<std::string> distinct;
      for (const auto& t : ep.targets) {
        distinct.insert(t.category + "|" + t.relation + "|" + t.reference);
        targets.push_back(t);
        ++generated;
      }
      EXPECT_EQ(distinct.size(), 3u);  // no unsatisfiable target twice in one episode
    }
    for (const auto& t : enumerateExtendedTargets(s)) {
      if (t.kind == InstructionKind::kUnsatisfiable) targets.push_back(t);
    }
    for (const auto& t : targets) {
      EXPECT_EQ(t.kind, InstructionKind::kUnsatisfiable) << t.instruction;
      EXPECT_FALSE(t.satisfiable) << t.instruction;
      EXPECT_EQ(t.relationCount(), 1) << t.instruction;
      ++shapes[t.relation];
      // The category exists (the decoy is the first of them) and so does the reference.
      const auto same = instancesOf(s, t.category);
      ASSERT_FALSE(same.empty()) << t.instruction;
      EXPECT_EQ(same.front()->id, t.instance_id) << t.instruction;
      EXPECT_TRUE(referenceExists(s, t.reference)) << t.instruction;
      // No instance of the category meets the constraint.
      for (const Instance* y : same) {
        const auto h = relationHolds(s, *y, t.relation, t.reference);
        ASSERT_TRUE(h.has_value()) << t.instruction;
        EXPECT_FALSE(*h) << t.instruction << " holds for #" << y->id;
      }
    }
  }
  EXPECT_GT(generated, 0);
  // Every shape: in a room, a placement on furniture, not in a room.
  EXPECT_GT(shapes["in"], 0);
  EXPECT_GT(shapes["on"], 0);
  EXPECT_GT(shapes["next to"], 0);
  EXPECT_GT(shapes["under"] + shapes["inside"], 0);
  EXPECT_GT(shapes["not in"], 0);
}

TEST(Episodes, NonProximityObjectTargetsAreUnambiguous) {
  std::map<std::string, int> relations;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Scene s = generate(seed);
    for (const auto& t : enumerateExtendedTargets(s)) {
      if (t.kind != InstructionKind::kNonProximityObject) continue;
      ++relations[t.relation];
      EXPECT_TRUE(t.satisfiable);
      EXPECT_EQ(t.relationCount(), 1);
      EXPECT_EQ(t.instruction, "find the " + t.category + " " + t.relation + " the " + t.reference);
      const auto same = instancesOf(s, t.category);
      EXPECT_GE(same.size(), 2u) << t.instruction;
      EXPECT_TRUE(t.ambiguous_category);
      // The reference is furniture of the scene, not a room.
      EXPECT_FALSE(roomTypeFromText(t.reference).has_value()) << t.instruction;
      const auto refs = instancesOf(s, t.reference);
      ASSERT_FALSE(refs.empty()) << t.instruction;
      EXPECT_EQ(refs.front()->kind, InstanceKind::kFurniture) << t.instruction;
      int matches = 0;
      for (const Instance* y : same) {
        const auto h = relationHolds(s, *y, t.relation, t.reference);
        ASSERT_TRUE(h.has_value()) << t.instruction;
        matches += *h;
        if (*h) {
          EXPECT_EQ(y->id, t.instance_id) << t.instruction;
        }
      }
      EXPECT_EQ(matches, 1) << t.instruction;
    }
    EpisodeConfig c;
    c.count = 3;
    c.kinds = {InstructionKind::kNonProximityObject};
    auto eps = generateEpisodes(s, c);
    if (!eps.hasValue()) continue;  // a small house may offer too few
    for (const auto& ep : *eps) {
      for (const auto& t : ep.targets) EXPECT_EQ(t.kind, InstructionKind::kNonProximityObject);
    }
  }
  EXPECT_GT(relations["not near"], 0);
  EXPECT_GT(relations["away from"], 0);
  EXPECT_GT(relations["far from"], 0);
}

TEST(Episodes, JsonKeepsSatisfiable) {
  const Scene s = generate(2);
  EpisodeConfig c;
  c.count = 4;
  c.kinds = {InstructionKind::kUnsatisfiable, InstructionKind::kNonProximityObject,
             InstructionKind::kSimple};
  auto eps = generateEpisodes(s, c);
  ASSERT_TRUE(eps.hasValue()) << eps.status().toString();
  int unsatisfiable = 0, satisfiable = 0;
  for (const auto& ep : *eps) {
    for (const auto& t : ep.targets) (t.satisfiable ? satisfiable : unsatisfiable)++;
  }
  ASSERT_GT(unsatisfiable, 0);
  ASSERT_GT(satisfiable, 0);
  const std::string text = episodesToJson(*eps);
  EXPECT_NE(text.find("\"satisfiable\": false"), std::string::npos);
  auto back = episodesFromJson(text);
  ASSERT_TRUE(back.hasValue()) << back.status().toString();
  ASSERT_EQ(back->size(), eps->size());
  for (std::size_t e = 0; e < eps->size(); ++e) {
    ASSERT_EQ((*back)[e].targets.size(), (*eps)[e].targets.size());
    for (std::size_t i = 0; i < (*eps)[e].targets.size(); ++i) {
      EXPECT_EQ((*back)[e].targets[i].satisfiable, (*eps)[e].targets[i].satisfiable);
      EXPECT_EQ((*back)[e].targets[i].kind, (*eps)[e].targets[i].kind);
    }
  }
  EXPECT_EQ(episodesToJson(*back), text);
  // A file without the key (older files): satisfiable.
  const std::string old = R"({"format": "divnav-sim-episodes", "version": 1, "simulated": true,
    "episodes": [{"id": 0, "scene_seed": 2, "start": {"x_m": 1, "y_m": 2, "yaw_rad": 0},
      "targets": [{"instruction": "find the towel in the kitchen", "kind": "unsatisfiable",
                   "instance_id": 5, "category": "towel", "relation": "in",
                   "reference": "kitchen"}]}]})";
  auto loaded = episodesFromJson(old);
  ASSERT_TRUE(loaded.hasValue()) << loaded.status().toString();
  ASSERT_EQ(loaded->front().targets.size(), 1u);
  EXPECT_TRUE(loaded->front().targets.front().satisfiable);
  EXPECT_EQ(loaded->front().targets.front().kind, InstructionKind::kUnsatisfiable);
}

}  // namespace
}  // namespace divnav::sim
