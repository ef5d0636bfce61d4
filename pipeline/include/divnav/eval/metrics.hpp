#pragma once
/// @file metrics.hpp
/// MultiON-2024-style metrics over episode results (paper section IV, method.md section 9).
///
/// Per target an outcome: success (FOUND within the success radius of the right instance), false
/// positive (FOUND anywhere else), TNF (the search ended without FOUND: no candidate left or the
/// step budget spent), or not attempted (MultiON protocol: an earlier target failed, which ends
/// the episode). Definitions, over E episodes, T targets, A attempted targets:
/// - SRAT     = successes / A (success rate per attempted target).
/// - Progress = mean over episodes of successes / targets of the episode.
/// - Success  = fraction of episodes with every target found.
/// - FP       = false positives / A;   TNF = not-found terminations / A (SRAT + FP + TNF = 1).
/// - An unsatisfiable target (issue 17) succeeds when the search ends with
///   "constraint_not_satisfied"; a satisfiable one that ends so is a not-found (a wrong "no").
/// - per-object SR = successes / T (the real-world table; equals SRAT when all are attempted).
/// - SPL      = mean over attempted targets of S * l / max(p, l): l the geodesic shortest path
///              from where the target's search began to the target's success region, p the path
///              the agent travelled during that search (MultiON's per-target SPL; targets whose
///              l is unknown are left out of the mean).
/// By instruction kind (simple, attribute, proximity, two-relation, non-proximity, demand,
/// fine-grained) and by the number of spatial relations the instruction states (0, 1, 2): the
/// same rates over that group's attempted targets (the paper's Table II). TNF split by cause (the
/// termination: step_budget = budget spent with candidates left, no_candidates = with none left
/// even after resetting C, approach_timeout = budget spent approaching a detection never reached,
/// episode_cap = the runner's safety cap).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace divnav::eval {

enum class Protocol { kMultiOn, kRealWorld };
const char* protocolName(Protocol p) noexcept;

enum class TargetOutcome { kSuccess, kFalsePositive, kNotFound, kNotAttempted };
const char* targetOutcomeName(TargetOutcome o) noexcept;

struct TargetResult {
  std::string instruction;
  std::string kind;   ///< simple, attribute, proximity, two-relation, non-proximity, demand,
                      ///< fine-grained.
  int relations = 0;  ///< Spatial relations the instruction states (0, 1, 2).
  TargetOutcome outcome = TargetOutcome::kNotAttempted;
  int steps = 0;                 ///< Agent steps spent on this target.
  double path_length_m = 0.0;    ///< Travelled during this target's search.
  double shortest_m = -1.0;      ///< Geodesic shortest path (-1: unknown / unreachable).
  double found_distance_m = -1;  ///< At FOUND: distance from the agent to the target footprint.
  /// "found", "step_budget", "no_candidates", "approach_timeout", "episode_cap", "".
  std::string termination;
  int validations = 0;        ///< Validation requests during this target.
  int rejections = 0;         ///< Places given up (validation rejections, blocked, timed out).
  int approach_timeouts = 0;  ///< Of those, approaches that hit the approach timeout.
  int checked_resets = 0;     ///< C resets because no goal was left.
  std::vector<std::string> query_set;  ///< Q the map was queried with.
  bool primary_ok = true;              ///< The decomposition's primary names the target's category.
  /// False for an unsatisfiable instruction (simulator, issue 17): success is ending it with
  /// "constraint_not_satisfied", any FOUND is a false positive.
  bool satisfiable = true;
  std::string termination_detail;  ///< The mission's evidence or reason ("" if none).
};

struct EpisodeResult {
  int episode_id = 0;
  std::uint64_t scene_seed = 0;
  std::string method;
  std::vector<TargetResult> targets;
  int total_steps = 0;
  double wall_s = 0.0;
};

struct KindRow {
  int targets = 0;
  int attempted = 0;
  int success = 0;
  int false_positive = 0;
  int not_found = 0;
  int validations = 0;    ///< Validation requests over the attempted targets.
  int primary_wrong = 0;  ///< Attempted targets whose decomposed primary is another category.
};

struct Summary {
  int episodes = 0;
  int targets = 0;
  int attempted = 0;
  int successes = 0;
  int false_positives = 0;
  int not_found = 0;
  double srat = 0.0;
  double progress = 0.0;
  double success = 0.0;
  double fp_rate = 0.0;
  double tnf_rate = 0.0;
  double per_object_sr = 0.0;
  double spl = 0.0;
  int spl_targets = 0;
  int validations = 0;  ///< Validation requests over all attempted targets.
  std::map<std::string, KindRow> by_kind;
  std::map<int, KindRow> by_relations;    ///< Key: the number of stated relations.
  std::map<std::string, int> tnf_causes;  ///< Termination of the not-found targets.
};

/// The metrics of the definitions above (an empty input gives zeros).
Summary summarize(const std::vector<EpisodeResult>& episodes);

/// JSON of one episode result / of a summary (with the per-kind table).
std::string episodeToJson(const EpisodeResult& e);
std::string summaryToJson(const Summary& s);
/// A Markdown table row set: the main metrics, and the by-kind table.
std::string summaryMarkdown(const std::string& label, const Summary& s);
std::string kindTableMarkdown(const std::string& label, const Summary& s);

/// Parses an episodeToJson() text (for results written by worker processes).
bool episodeFromJson(const std::string& text, EpisodeResult& out);

}  // namespace divnav::eval
