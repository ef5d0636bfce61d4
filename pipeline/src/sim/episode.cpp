// SIMULATION ONLY: MultiON-style episodes in simulated houses.
#include "divnav/sim/episode.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "divnav/sim/scene_relations.hpp"
#include "divnav/sim/sim_random.hpp"
#include "divnav/sim/vocabulary.hpp"

namespace divnav::sim {
namespace {

/// Command frames around the target's noun phrase: mostly phrasings the lexicon's command
/// prefixes cover, in several word orders and with punctuation.
struct Frame {
  const char* before;
  const char* after;
};
constexpr Frame kFrames[] = {
    {"find the ", ""},
    {"go to the ", ""},
    {"look for the ", ""},
    {"navigate to the ", ""},
    {"where is the ", "?"},
    {"can you find the ", "?"},
    {"please find me the ", "."},
    {"I'm looking for the ", "."},
    {"search for the ", ""},
    {"take me to the ", ""},
    {"show me the ", ""},
    {"locate the ", ""},
    {"could you look for the ", ", please?"},
    {"I want to find the ", ""},
    {"the ", ""},
    {"Find the ", "!"},
};

/// Relation words the templates use for a recorded relation (all in the lexicon and understood
/// by scene_relations).
std::vector<std::string> relationWords(const std::string& relation) {
  if (relation == "on") return {"on", "on top of"};
  if (relation == "inside") return {"in", "inside"};
  if (relation == "under") return {"under", "underneath", "beneath"};
  if (relation == "next to") return {"next to", "beside", "by"};
  return {relation};
}

template <typename T>
const T& pickOne(SimRandom& rng, const std::vector<T>& items) {
  return items[rng.index(items.size())];
}

/// The category's name, or with probability 0.35 one of its synonyms.
std::string nounFor(const std::string& category, SimRandom& rng) {
  const CategoryInfo* info = findCategory(category);
  if (info == nullptr || info->synonyms.empty() || !rng.bernoulli(0.35)) return category;
  return pickOne(rng, info->synonyms);
}

/// The room's name, or with probability 0.35 another word for it ("lounge", "restroom").
std::string roomFor(const std::string& room, SimRandom& rng) {
  const auto type = roomTypeFromText(room);
  if (!type || !rng.bernoulli(0.35)) return room;
  std::vector<std::string> words;
  for (const auto& [word, t] : roomWords()) {
    if (t == *type) words.push_back(word);
  }
  return pickOne(rng, words);
}

/// A reference: a room word or a category name, either with its synonyms.
std::string referenceFor(const std::string& reference, SimRandom& rng) {
  return roomTypeFromText(reference) ? roomFor(reference, rng) : nounFor(reference, rng);
}

/// " that is ", " which is " or " " in front of a relation.
std::string linkFor(SimRandom& rng) {
  static const std::vector<std::string> links = {" ", " ", " ", " that is ", " which is "};
  return pickOne(rng, links);
}

std::string frame(const std::string& phrase, SimRandom& rng) {
  const Frame& f = kFrames[rng.index(std::size(kFrames))];
  return std::string(f.before) + phrase + f.after;
}

/// Non-structure instances by category, in scene order.
using CategoryIndex = std::map<std::string, std::vector<const Instance*>>;

CategoryIndex indexByCategory(const Scene& scene) {
  CategoryIndex by_category;
  for (const auto& inst : scene.instances) {
    if (inst.kind != InstanceKind::kStructure) by_category[inst.category].push_back(&inst);
  }
  return by_category;
}

/// How many of `instances` satisfy every (relation, reference) pair; *match = the last of them.
int countMatching(const Scene& scene, const std::vector<const Instance*>& instances,
                  std::initializer_list<std::pair<std::string, std::string>> constraints,
                  const Instance** match) {
  int n = 0;
  for (const Instance* y : instances) {
    bool all = true;
    for (const auto& [relation, reference] : constraints) {
      const auto h = relationHolds(scene, *y, relation, reference);
      all = all && h && *h;
    }
    if (all) {
      ++n;
      *match = y;
    }
  }
  return n;
}

/// Free cells (agent disc fits) over the scene's floor plan.
class ReachGrid {
 public:
  ReachGrid(const Scene& scene, const AgentConfig& agent, double cell_m) : cell_m_(cell_m) {
    const ObstacleMap obstacles(scene, agent);
    const Box b = scene.bounds();
    x0_ = b.min_m.x();
    y0_ = b.min_m.y();
    nx_ = std::max(1, static_cast<int>(std::ceil(b.size().x() / cell_m)));
    ny_ = std::max(1, static_cast<int>(std::ceil(b.size().y() / cell_m)));
    free_.assign(static_cast<std::size_t>(nx_) * ny_, 0);
    for (int iy = 0; iy < ny_; ++iy) {
      for (int ix = 0; ix < nx_; ++ix) {
        free_[index(ix, iy)] = obstacles.discFree(cx(ix), cy(iy), agent.radius_m) ? 1 : 0;
      }
    }
  }
  std::size_t index(int ix, int iy) const { return static_cast<std::size_t>(iy) * nx_ + ix; }
  double cx(int ix) const { return x0_ + (ix + 0.5) * cell_m_; }
  double cy(int iy) const { return y0_ + (iy + 0.5) * cell_m_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  bool isFree(std::size_t i) const { return free_[i] != 0; }
  std::size_t cellCount() const { return free_.size(); }

  /// 8-connected flood fill from cell `start`.
  std::vector<std::uint8_t> reachable(std::size_t start) const {
    std::vector<std::uint8_t> seen(free_.size(), 0);
    std::deque<std::size_t> queue{start};
    seen[start] = 1;
    while (!queue.empty()) {
      const std::size_t i = queue.front();
      queue.pop_front();
      const int ix = static_cast<int>(i % nx_), iy = static_cast<int>(i / nx_);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx, jy = iy + dy;
          if ((dx == 0 && dy == 0) || jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) continue;
          const std::size_t j = index(jx, jy);
          // Diagonal moves need both side cells free (no corner cutting).
          if (dx != 0 && dy != 0 && (!free_[index(jx, iy)] || !free_[index(ix, jy)])) continue;
          if (free_[j] && !seen[j]) {
            seen[j] = 1;
            queue.push_back(j);
          }
        }
      }
    }
    return seen;
  }

  /// True if a reachable cell centre lies within radius of the box footprint.
  bool reaches(const std::vector<std::uint8_t>& seen, const Box& target, double radius) const {
    const int ix0 = std::max(0, static_cast<int>((target.min_m.x() - radius - x0_) / cell_m_));
    const int ix1 =
        std::min(nx_ - 1, static_cast<int>((target.max_m.x() + radius - x0_) / cell_m_));
    const int iy0 = std::max(0, static_cast<int>((target.min_m.y() - radius - y0_) / cell_m_));
    const int iy1 =
        std::min(ny_ - 1, static_cast<int>((target.max_m.y() + radius - y0_) / cell_m_));
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        if (!seen[index(ix, iy)]) continue;
        const double dx = std::max({target.min_m.x() - cx(ix), 0.0, cx(ix) - target.max_m.x()});
        const double dy = std::max({target.min_m.y() - cy(iy), 0.0, cy(iy) - target.max_m.y()});
        if (std::hypot(dx, dy) <= radius) return true;
      }
    }
    return false;
  }

 private:
  double cell_m_, x0_ = 0, y0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> free_;
};

}  // namespace

const std::vector<InstructionKind>& allInstructionKinds() {
  static const std::vector<InstructionKind> kinds = {
      InstructionKind::kSimple,      InstructionKind::kAttribute,    InstructionKind::kRelation,
      InstructionKind::kDemand,      InstructionKind::kNonProximity, InstructionKind::kFineGrained,
      InstructionKind::kTwoRelations};
  return kinds;
}

const std::vector<InstructionKind>& extendedInstructionKinds() {
  static const std::vector<InstructionKind> kinds = {InstructionKind::kNonProximityObject,
                                                     InstructionKind::kUnsatisfiable};
  return kinds;
}

const char* instructionKindName(InstructionKind kind) noexcept {
  switch (kind) {
    case InstructionKind::kSimple:
      return "simple";
    case InstructionKind::kAttribute:
      return "attribute";
    case InstructionKind::kRelation:
      return "relation";
    case InstructionKind::kDemand:
      return "demand";
    case InstructionKind::kNonProximity:
      return "non_proximity";
    case InstructionKind::kFineGrained:
      return "fine_grained";
    case InstructionKind::kTwoRelations:
      return "two_relations";
    case InstructionKind::kNonProximityObject:
      return "non_proximity_object";
    case InstructionKind::kUnsatisfiable:
      return "unsatisfiable";
  }
  return "unknown";
}

std::optional<InstructionKind> instructionKindFromName(std::string_view name) {
  for (const auto* list : {&allInstructionKinds(), &extendedInstructionKinds()}) {
    for (const auto k : *list) {
      if (name == instructionKindName(k)) return k;
    }
  }
  return std::nullopt;
}

Status EpisodeConfig::validate() const {
  if (count < 1 || count > 100000)
    return {ErrorCode::kInvalidArgument, "episode count must be 1..100000"};
  if (targets_per_episode < 1 || targets_per_episode > 20) {
    return {ErrorCode::kInvalidArgument, "targets_per_episode must be 1..20"};
  }
  if (!std::isfinite(success_radius_m) || success_radius_m <= 0.0) {
    return {ErrorCode::kInvalidArgument, "success_radius_m must be > 0"};
  }
  if (!std::isfinite(grid_m) || grid_m < 0.01 || grid_m > 0.5) {
    return {ErrorCode::kInvalidArgument, "grid_m must be in [0.01, 0.5]"};
  }
  return agent.validate();
}

std::vector<EpisodeTarget> enumerateTargets(const Scene& scene) {
  std::vector<EpisodeTarget> out;
  std::set<std::string> seen_instructions;
  CategoryIndex by_category = indexByCategory(scene);
  std::map<std::string, int> fine_count;
  for (const auto& inst : scene.instances) {
    if (inst.kind == InstanceKind::kStructure) continue;
    if (!inst.attributes.fine_name.empty()) ++fine_count[inst.attributes.fine_name];
  }
  const auto add = [&](EpisodeTarget t, const Instance& inst, const std::string& text) {
    if (!seen_instructions.insert(text).second) return;
    t.instruction = text;
    t.instance_id = inst.id;
    t.category = inst.category;
    t.ambiguous_category = by_category[inst.category].size() > 1;
    out.push_back(std::move(t));
  };
  const auto target = [](InstructionKind kind, std::string relation = "",
                         std::string reference = "") {
    EpisodeTarget t;
    t.kind = kind;
    t.relation = std::move(relation);
    t.reference = std::move(reference);
    return t;
  };
  // Instances of `category` for which every (relation, reference) pair holds.
  const auto countMatchingIn =
      [&](const std::string& category,
          std::initializer_list<std::pair<std::string, std::string>> constraints,
          const Instance** match) {
        return countMatching(scene, by_category[category], constraints, match);
      };
  const auto roomOf = [&](const Instance& inst) {
    return std::string(roomTypeName(scene.rooms[static_cast<std::size_t>(inst.room_id)].type));
  };
  for (const auto& inst : scene.instances) {
    if (inst.kind == InstanceKind::kStructure) continue;
    const auto& same = by_category[inst.category];
    if (same.size() == 1 && inst.category != "rug") {
      add(target(InstructionKind::kSimple), inst, "find the " + inst.category);
    }
    if (same.size() > 1) {
      for (const std::string* attr : {&inst.attributes.colour, &inst.attributes.material}) {
        if (attr->empty()) continue;
        const auto n = std::count_if(same.begin(), same.end(), [&](const Instance* y) {
          return y->attributes.colour == *attr || y->attributes.material == *attr;
        });
        if (n == 1) {
          EpisodeTarget t = target(InstructionKind::kAttribute);
          t.attribute = *attr;
          add(t, inst, "find the " + *attr + " " + inst.category);
          break;
        }
      }
      // Containment in a room.
      if (inst.room_id >= 0) {
        const std::string room = roomOf(inst);
        const Instance* match = nullptr;
        if (countMatchingIn(inst.category, {{"in", room}}, &match) == 1 && match == &inst) {
          add(target(InstructionKind::kRelation, "in", room), inst,
              "find the " + inst.category + " in the " + room);
        }
      }
    }
    for (const Relation& r : inst.relations) {
      if (r.type == RelationType::kIn || r.type == RelationType::kNear) continue;
      const Instance* t = scene.findInstance(r.target_id);
      if (t == nullptr || t->kind != InstanceKind::kFurniture) continue;
      const std::string word = relationTypeName(r.type);
      const std::string phrase = inst.category + " " + word + " the " + t->category;
      const Instance* match = nullptr;
      if (countMatchingIn(inst.category, {{word, t->category}}, &match) == 1 && match == &inst) {
        add(target(InstructionKind::kRelation, word, t->category), inst, "find the " + phrase);
      }
      // Two relations: the placement and the room ("the cup on the table in the kitchen").
      if (same.size() > 1 && inst.room_id >= 0) {
        const std::string room = roomOf(inst);
        if (countMatchingIn(inst.category, {{word, t->category}, {"in", room}}, &match) == 1 &&
            match == &inst) {
          EpisodeTarget two = target(InstructionKind::kTwoRelations, word, t->category);
          two.relation2 = "in";
          two.reference2 = room;
          add(two, inst, "find the " + phrase + " in the " + room);
        }
      }
    }
    if (!inst.attributes.fine_name.empty() && fine_count[inst.attributes.fine_name] == 1) {
      EpisodeTarget t = target(InstructionKind::kFineGrained);
      t.attribute = inst.attributes.fine_name;  // the fine name stands for the object
      add(t, inst, "find the " + inst.attributes.fine_name);
    }
  }
  for (const Demand& d : demands()) {
    const auto it = by_category.find(d.category);
    if (it != by_category.end() && it->second.size() == 1) {
      add(target(InstructionKind::kDemand), *it->second.front(), d.texts.front());
    }
  }
  for (const auto& [category, list] : by_category) {
    if (list.size() < 2) continue;
    std::set<RoomType> rooms;
    for (const Instance* y : list) {
      if (y->room_id >= 0) rooms.insert(scene.rooms[static_cast<std::size_t>(y->room_id)].type);
    }
    if (rooms.size() < 2) continue;
    for (const RoomType room : rooms) {
      const Instance* match = nullptr;
      const std::string name = roomTypeName(room);
      if (countMatchingIn(category, {{"not in", name}}, &match) == 1) {
        add(target(InstructionKind::kNonProximity, "not in", name), *match,
            "find the " + category + " not in the " + name);
      }
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const EpisodeTarget& a, const EpisodeTarget& b) {
    return static_cast<int>(a.kind) < static_cast<int>(b.kind);
  });
  return out;
}

std::vector<EpisodeTarget> enumerateExtendedTargets(const Scene& scene) {
  std::vector<EpisodeTarget> out;
  std::set<std::string> seen_instructions;
  const CategoryIndex by_category = indexByCategory(scene);
  // Canonical text "find the <category> <relation> the <reference>", deduplicated by text.
  const auto add = [&](InstructionKind kind, const std::string& relation,
                       const std::string& reference, const Instance& inst, bool satisfiable) {
    std::string text = "find the " + inst.category + " " + relation + " the " + reference;
    if (!seen_instructions.insert(text).second) return;
    EpisodeTarget t;
    t.instruction = std::move(text);
    t.kind = kind;
    t.instance_id = inst.id;
    t.category = inst.category;
    t.relation = relation;
    t.reference = reference;
    t.ambiguous_category = by_category.at(inst.category).size() > 1;
    t.satisfiable = satisfiable;
    out.push_back(std::move(t));
  };
  // Furniture categories of the scene. Rugs take no proximity relations, so no proximity phrase
  // about them is checkable.
  std::set<std::string> furniture;
  for (const auto& [category, list] : by_category) {
    if (list.front()->kind == InstanceKind::kFurniture) furniture.insert(category);
  }
  // kNonProximityObject: exactly one instance of a repeated category is not near / far from the
  // furniture category (which exists).
  for (const auto& [category, list] : by_category) {
    if (list.size() < 2 || category == "rug") continue;
    for (const std::string& reference : furniture) {
      if (reference == category || reference == "rug") continue;
      for (const char* relation : {"not near", "away from", "far from"}) {
        const Instance* match = nullptr;
        if (countMatching(scene, list, {{relation, reference}}, &match) == 1) {
          add(InstructionKind::kNonProximityObject, relation, reference, *match, true);
        }
      }
    }
  }
  // kUnsatisfiable: the category and the reference exist, no instance meets the constraint.
  // Placements only name furniture that something in the scene is recorded on / inside / next to
  // / under (a plausible support).
  std::set<RoomType> room_types;
  for (const Room& r : scene.rooms) room_types.insert(r.type);
  constexpr RelationType kPlacements[] = {RelationType::kOn, RelationType::kInside,
                                          RelationType::kNextTo, RelationType::kUnder};
  std::map<RelationType, std::set<std::string>> supports;
  for (const Instance& inst : scene.instances) {
    for (const Relation& r : inst.relations) {
      const Instance* t = scene.findInstance(r.target_id);
      if (t == nullptr || t->kind != InstanceKind::kFurniture) continue;
      if (std::find(std::begin(kPlacements), std::end(kPlacements), r.type) !=
          std::end(kPlacements)) {
        supports[r.type].insert(t->category);
      }
    }
  }
  for (const auto& [category, list] : by_category) {
    const Instance& decoy = *list.front();  // first in scene order: meets nothing stated below
    const Instance* match = nullptr;
    for (const RoomType room : room_types) {
      const std::string name = roomTypeName(room);
      if (countMatching(scene, list, {{"in", name}}, &match) == 0) {
        add(InstructionKind::kUnsatisfiable, "in", name, decoy, false);
      }
    }
    if (decoy.kind == InstanceKind::kObject) {
      for (const RelationType type : kPlacements) {
        const std::string word = relationTypeName(type);
        for (const std::string& reference : supports[type]) {
          if (reference == category) continue;
          if (countMatching(scene, list, {{word, reference}}, &match) == 0) {
            add(InstructionKind::kUnsatisfiable, word, reference, decoy, false);
          }
        }
      }
    }
    for (const RoomType room : room_types) {
      const std::string name = roomTypeName(room);
      if (countMatching(scene, list, {{"not in", name}}, &match) == 0) {
        add(InstructionKind::kUnsatisfiable, "not in", name, decoy, false);
      }
    }
  }
  return out;
}

std::string phraseTarget(const EpisodeTarget& t, SimRandom& rng) {
  std::string text;
  switch (t.kind) {
    case InstructionKind::kSimple:
      text = frame(nounFor(t.category, rng), rng);
      break;
    case InstructionKind::kAttribute:
      text = frame(t.attribute + " " + nounFor(t.category, rng), rng);
      break;
    case InstructionKind::kFineGrained:
      text = frame(t.attribute, rng);
      break;
    case InstructionKind::kDemand: {
      const std::string* chosen = &t.instruction;
      for (const Demand& d : demands()) {
        if (d.category == t.category) chosen = &pickOne(rng, d.texts);
      }
      text = *chosen;
      break;
    }
    case InstructionKind::kRelation:
    case InstructionKind::kTwoRelations: {
      text = nounFor(t.category, rng) + linkFor(rng) + pickOne(rng, relationWords(t.relation)) +
             " the " + referenceFor(t.reference, rng);
      if (t.kind == InstructionKind::kTwoRelations) {
        text += " " + t.relation2 + " the " + referenceFor(t.reference2, rng);
      }
      text = frame(text, rng);
      break;
    }
    case InstructionKind::kNonProximity: {
      static const std::vector<std::string> negations = {" not in the ", " that is not in the ",
                                                         " which isn't in the ", " outside the "};
      text = frame(
          nounFor(t.category, rng) + pickOne(rng, negations) + referenceFor(t.reference, rng), rng);
      break;
    }
    case InstructionKind::kNonProximityObject:
    case InstructionKind::kUnsatisfiable: {
      // The opt-in kinds draw in an explicit order (noun, relation words, reference, frame).
      static const std::map<std::string, std::vector<std::string>> negations = {
          {"not in",
           {" not in the ", " that is not in the ", " which isn't in the ", " outside the "}},
          {"not near", {" not near the ", " that is not near the ", " which isn't near the "}},
          {"away from", {" away from the ", " that is away from the ", " which is away from the "}},
          {"far from", {" far from the ", " that is far from the ", " which is far from the "}}};
      text = nounFor(t.category, rng);
      if (const auto it = negations.find(t.relation); it != negations.end()) {
        text += pickOne(rng, it->second);
      } else {  // a positive relation, as kRelation: "the towel that is in the kitchen"
        text += linkFor(rng);
        text += pickOne(rng, relationWords(t.relation)) + " the ";
      }
      text += referenceFor(t.reference, rng);
      text = frame(text, rng);
      break;
    }
  }
  return text;
}

Expected<std::vector<Episode>> generateEpisodes(const Scene& scene, const EpisodeConfig& config) {
  if (Status s = config.validate(); !s) return s;
  if (Status s = scene.validate(); !s) return s;
  const std::vector<InstructionKind>& kinds =
      config.kinds.empty() ? allInstructionKinds() : config.kinds;
  std::vector<EpisodeTarget> all = enumerateTargets(scene);
  // The opt-in kinds only when asked for: the default targets (and draws) stay as they were.
  const auto& extended = extendedInstructionKinds();
  if (std::any_of(kinds.begin(), kinds.end(), [&](InstructionKind k) {
        return std::find(extended.begin(), extended.end(), k) != extended.end();
      })) {
    std::vector<EpisodeTarget> more = enumerateExtendedTargets(scene);
    all.insert(all.end(), std::make_move_iterator(more.begin()),
               std::make_move_iterator(more.end()));
  }
  const ReachGrid grid(scene, config.agent, config.grid_m);
  std::vector<std::size_t> free_cells;
  for (std::size_t i = 0; i < grid.cellCount(); ++i) {
    if (grid.isFree(i)) free_cells.push_back(i);
  }
  if (free_cells.empty()) return Status{ErrorCode::kUnavailable, "the scene has no free floor"};
  SimRandom rng(deriveSeed(config.seed ^ splitMix64(scene.seed), "episodes"));
  const double reach_radius = config.success_radius_m - 0.5 * config.grid_m;
  std::vector<Episode> episodes;
  for (int e = 0; e < config.count; ++e) {
    bool made = false;
    for (int attempt = 0; attempt < 50 && !made; ++attempt) {
      const std::size_t start = free_cells[rng.index(free_cells.size())];
      const auto seen = grid.reachable(start);
      std::vector<const EpisodeTarget*> reachable;
      for (const auto& t : all) {
        if (std::find(kinds.begin(), kinds.end(), t.kind) == kinds.end()) continue;
        if (grid.reaches(seen, scene.instances[t.instance_id - 1].bounds, reach_radius)) {
          reachable.push_back(&t);
        }
      }
      Episode ep;
      ep.id = e;
      ep.scene_seed = scene.seed;
      ep.start = {grid.cx(static_cast<int>(start % grid.nx())),
                  grid.cy(static_cast<int>(start / grid.nx())), rng.uniform(-M_PI, M_PI)};
      // Distinct targets: satisfiable ones by instance, unsatisfiable ones by their canonical
      // instruction (their decoy is no goal, so it neither blocks nor is blocked by an instance).
      std::set<std::uint32_t> used;
      std::set<std::string> used_unsatisfiable;
      for (int slot = 0; slot < config.targets_per_episode; ++slot) {
        // The kind first (uniform over the kinds with a target left), then a target of it, so
        // every kind is as likely in every slot whatever the house offers most of.
        std::map<InstructionKind, std::vector<const EpisodeTarget*>> options;
        for (const EpisodeTarget* t : reachable) {
          const bool left = t->satisfiable ? used.count(t->instance_id) == 0
                                           : used_unsatisfiable.count(t->instruction) == 0;
          if (left) options[t->kind].push_back(t);
        }
        if (options.empty()) break;
        auto it = options.begin();
        std::advance(it, static_cast<std::ptrdiff_t>(rng.index(options.size())));
        const EpisodeTarget* chosen = pickOne(rng, it->second);
        if (chosen->satisfiable) {
          used.insert(chosen->instance_id);
        } else {
          used_unsatisfiable.insert(chosen->instruction);
        }
        EpisodeTarget target = *chosen;
        target.instruction = phraseTarget(*chosen, rng);
        ep.targets.push_back(std::move(target));
      }
      if (static_cast<int>(ep.targets.size()) == config.targets_per_episode) {
        episodes.push_back(std::move(ep));
        made = true;
      }
    }
    if (!made) {
      return Status{ErrorCode::kUnavailable, "could not find a start pose with " +
                                                 std::to_string(config.targets_per_episode) +
                                                 " reachable distinct targets"};
    }
  }
  return episodes;
}

std::string episodesToJson(const std::vector<Episode>& episodes, int indent) {
  using nlohmann::json;
  json j;
  j["format"] = "divnav-sim-episodes";
  j["version"] = 1;
  j["simulated"] = true;
  json list = json::array();
  for (const auto& ep : episodes) {
    json ej;
    ej["id"] = ep.id;
    ej["scene_seed"] = ep.scene_seed;
    ej["start"] = {{"x_m", ep.start.x_m}, {"y_m", ep.start.y_m}, {"yaw_rad", ep.start.yaw_rad}};
    json targets = json::array();
    for (const auto& t : ep.targets) {
      json tj = {{"instruction", t.instruction},
                 {"kind", instructionKindName(t.kind)},
                 {"instance_id", t.instance_id},
                 {"category", t.category},
                 {"relation", t.relation},
                 {"reference", t.reference},
                 {"relation2", t.relation2},
                 {"reference2", t.reference2},
                 {"attribute", t.attribute},
                 {"relations", t.relationCount()},
                 {"ambiguous_category", t.ambiguous_category}};
      // Written only when false: files of satisfiable targets stay byte-identical to before.
      if (!t.satisfiable) tj["satisfiable"] = false;
      targets.push_back(std::move(tj));
    }
    ej["targets"] = targets;
    list.push_back(ej);
  }
  j["episodes"] = list;
  return j.dump(indent);
}

Expected<std::vector<Episode>> episodesFromJson(std::string_view text) {
  using nlohmann::json;
  std::vector<Episode> out;
  try {
    const json j = json::parse(text);
    if (j.value("format", std::string()) != "divnav-sim-episodes" || j.value("version", 0) != 1) {
      return Status{ErrorCode::kParse, "not a divnav-sim-episodes v1 file"};
    }
    for (const auto& ej : j.at("episodes")) {
      Episode ep;
      ep.id = ej.at("id").get<int>();
      ep.scene_seed = ej.at("scene_seed").get<std::uint64_t>();
      ep.start = {ej.at("start").at("x_m").get<double>(), ej.at("start").at("y_m").get<double>(),
                  ej.at("start").at("yaw_rad").get<double>()};
      for (const auto& tj : ej.at("targets")) {
        EpisodeTarget t;
        t.instruction = tj.at("instruction").get<std::string>();
        const auto kind = instructionKindFromName(tj.at("kind").get<std::string>());
        if (!kind) return Status{ErrorCode::kParse, "unknown instruction kind"};
        t.kind = *kind;
        t.instance_id = tj.at("instance_id").get<std::uint32_t>();
        t.category = tj.at("category").get<std::string>();
        t.relation = tj.value("relation", std::string());
        t.reference = tj.value("reference", std::string());
        t.relation2 = tj.value("relation2", std::string());
        t.reference2 = tj.value("reference2", std::string());
        t.attribute = tj.value("attribute", std::string());
        t.ambiguous_category = tj.value("ambiguous_category", false);
        t.satisfiable = tj.value("satisfiable", true);  // missing: satisfiable (older files)
        ep.targets.push_back(t);
      }
      out.push_back(std::move(ep));
    }
  } catch (const std::exception& e) {
    return Status{ErrorCode::kParse, std::string("episodes JSON: ") + e.what()};
  }
  return out;
}

Status saveEpisodes(const std::vector<Episode>& episodes, const std::string& path) {
  std::ofstream out(path);
  if (!out) return {ErrorCode::kIo, "cannot open \"" + path + "\" for writing"};
  out << episodesToJson(episodes) << '\n';
  return out ? Status::ok() : Status{ErrorCode::kIo, "failed writing \"" + path + "\""};
}

Expected<std::vector<Episode>> loadEpisodes(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status{ErrorCode::kIo, "cannot open episodes file \"" + path + "\""};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return episodesFromJson(buffer.str());
}

}  // namespace divnav::sim
