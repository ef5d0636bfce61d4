#pragma once
/// @file episode.hpp
/// SIMULATION ONLY. MultiON-2024-style episodes in a simulated house: a start pose and a sequence
/// of targets, each a natural-language instruction with its ground-truth instance. Generation
/// picks targets that are unambiguous given the instruction (exactly one instance matches) and
/// reachable from the start (a free cell within success_radius_m of the target's footprint).
/// Each target's kind is drawn uniformly from the kinds the start can reach (every kind of the
/// paper's Table II), then a target of that kind; the instruction is written from one of several
/// templates of its kind, with synonyms of the category, the reference and the room from the
/// simulator's vocabulary (so the decomposer does not only see one phrasing). Two opt-in kinds
/// beyond the paper (negative relation to furniture; unsatisfiable instructions) are generated only
/// when asked for.
/// JSON format "divnav-sim-episodes" v1, documented in docs/simulator.md.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {

enum class InstructionKind {
  kSimple,        ///< "find the towel"
  kAttribute,     ///< "find the blue rug"
  kRelation,      ///< proximity/containment: "the remote on the coffee table", "the towel in the
                  ///< bathroom"
  kDemand,        ///< "I need to dry my hands"
  kNonProximity,  ///< "the chair not in the kitchen"
  kFineGrained,   ///< "find the mantel clock"
  kTwoRelations,  ///< Two proximity relations: "the cup on the table in the kitchen"
  // Opt-in kinds beyond the paper's Table II (extendedInstructionKinds()): never in the default
  // mix, only generated when EpisodeConfig::kinds names them.
  kNonProximityObject,  ///< Negative relation to furniture: "the chair not near the sofa", "the
                        ///< cup away from the sink", "the lamp far from the bed"
  kUnsatisfiable,       ///< No instance meets the stated constraint: "the towel in the kitchen"
                        ///< while no towel is in a kitchen (EpisodeTarget::satisfiable = false)
};
/// The paper's seven kinds, in enum order: the default episode mix.
const std::vector<InstructionKind>& allInstructionKinds();
/// The opt-in kinds (kNonProximityObject, kUnsatisfiable), in enum order. Not in
/// allInstructionKinds(); generated only when EpisodeConfig::kinds names them.
const std::vector<InstructionKind>& extendedInstructionKinds();
/// Names of every kind, opt-in ones included ("non_proximity_object", "unsatisfiable").
const char* instructionKindName(InstructionKind kind) noexcept;
std::optional<InstructionKind> instructionKindFromName(std::string_view name);

struct EpisodeTarget {
  std::string instruction;
  InstructionKind kind = InstructionKind::kSimple;
  std::uint32_t instance_id = 0;    ///< Ground truth (evaluation only).
  std::string category;             ///< The target's category.
  std::string relation;             ///< "on", "in", "not in", ... ("" if none).
  std::string reference;            ///< The related object or room ("" if none).
  std::string relation2;            ///< kTwoRelations: the second relation ("in").
  std::string reference2;           ///< kTwoRelations: its room.
  std::string attribute;            ///< kAttribute: the colour or material word.
  bool ambiguous_category = false;  ///< Other instances of the category exist in the scene.
  /// false for kUnsatisfiable: no instance of the category meets the instruction, so the right
  /// outcome is not to declare FOUND anywhere (any FOUND is wrong). instance_id then names a
  /// "decoy": the first instance of the category in scene order, which does not meet it; it is
  /// used only for the reachability check at generation, never as ground truth.
  bool satisfiable = true;

  /// Spatial relations the instruction states: 0, 1 (relation, non-proximity, unsatisfiable) or 2.
  int relationCount() const noexcept { return relation.empty() ? 0 : (relation2.empty() ? 1 : 2); }
};

struct Episode {
  int id = 0;
  std::uint64_t scene_seed = 0;
  AgentPose start;
  std::vector<EpisodeTarget> targets;
};

struct EpisodeConfig {
  int count = 10;
  std::uint64_t seed = 1;
  int targets_per_episode = 3;
  double success_radius_m = 0.5;  ///< FOUND counts within this distance of the target footprint.
  double grid_m = 0.05;           ///< Reachability grid resolution.
  /// The kinds targets are drawn from (empty: allInstructionKinds(), the paper's seven). Opt-in
  /// kinds (extendedInstructionKinds()) are used only when named here. A slot with no reachable
  /// target of these kinds makes the start pose unusable.
  std::vector<InstructionKind> kinds;
  AgentConfig agent;

  Status validate() const;
};

/// Every unambiguous target of the paper's kinds (allInstructionKinds()) the scene offers, in a
/// deterministic order, each with its canonical instruction ("find the cup on the table").
std::vector<EpisodeTarget> enumerateTargets(const Scene& scene);

/// Targets of the opt-in kinds (extendedInstructionKinds()), kind by kind in enum order, each with
/// its canonical instruction: kNonProximityObject (exactly one instance of a repeated category
/// satisfies "not near" / "away from" / "far from" a furniture category of the scene) and
/// kUnsatisfiable (the category and the reference exist, no instance meets "in <room>",
/// "<on|inside|next to|under> <furniture>" or "not in <room>"; instance_id is the decoy).
std::vector<EpisodeTarget> enumerateExtendedTargets(const Scene& scene);

/// The target's instruction in one of its kind's templates, with synonyms (drawn from `rng`).
/// The target stays the same instance: synonyms name the same category, room words the same room.
std::string phraseTarget(const EpisodeTarget& target, SimRandom& rng);

/// Generates episodes; deterministic in (scene, config). kUnavailable if the scene has too few
/// reachable targets for a start pose. Targets of one episode are distinct: satisfiable targets
/// by instance id, unsatisfiable ones by canonical instruction (a decoy id neither blocks nor is
/// blocked by satisfiable targets of that instance: the decoy is not a goal).
Expected<std::vector<Episode>> generateEpisodes(const Scene& scene, const EpisodeConfig& config);

std::string episodesToJson(const std::vector<Episode>& episodes, int indent = 1);
Expected<std::vector<Episode>> episodesFromJson(std::string_view text);
Status saveEpisodes(const std::vector<Episode>& episodes, const std::string& path);
Expected<std::vector<Episode>> loadEpisodes(const std::string& path);

}  // namespace divnav::sim
