#pragma once
/// @file goal_selector.hpp
/// Greedy goal selection over frontier and cluster candidates (shared/docs/method.md section 8),
/// with goal stickiness, cycle avoidance and blacklisting. Per select() call, in this order:
///  1. Candidates within blacklist_radius_m of a blacklisted point are ignored.
///  2. Progress (method.md: "blacklist a goal after about 10 frames stuck"): a call is a frame
///     with progress if the agent got closer to the goal than ever by progress_epsilon_m, or moved
///     at least progress_epsilon_m, or turned at least progress_epsilon_rad since the previous
///     call. After stuck_frames consecutive frames without progress (the agent does not move: it
///     is blocked, or it stopped at a goal that does not go away) the goal is blacklisted and
///     dropped. When stickiness moves the goal by more than progress_epsilon_m (a receding
///     frontier), the distance baseline becomes the distance to the moved goal.
///  3. Stickiness: if a goal is held and a remaining candidate lies within stickiness_radius_m of
///  it
///     with score >= last score - stickiness_tolerance, the goal stays (it moves to the nearest
///     such candidate, and the last score becomes that candidate's score).
///  4. Otherwise the highest-scoring candidate wins, where candidates within
///     stickiness_radius_m of a recently abandoned goal (the last history_size goals) compete with
///     their score minus revisit_penalty: flipping back to a goal needs a clear margin
///     (hysteresis). A goal abandoned max_revisits times in one query is blacklisted.
/// reset() starts a new query (clears goal, history and blacklist).
///
/// Who decides what (one rule for the search goal, here):
/// - GoalSelector::select() runs in the select stage once per S_comb frame: it proposes a goal
///   (CandidatesMsg::chosen_index) from what the map shows, with stickiness and its own blacklist
///   of goals it got stuck on.
/// - GoalExclusions is the mission's knowledge the map does not show: places where a detection
///   was rejected (validation said no, or the object could not be approached) and search goals
///   reached and looked around at. The mission (MissionController) owns one per query.
/// - GoalSelector::resolve() is the one rule that turns the proposal into the search goal the
///   agent drives to: the proposal unless it is excluded, else the best remaining candidate. The
///   mission applies it after its own step, so a place rejected in that step is already excluded
///   (in lockstep the select stage decided earlier in the same step, without knowing it).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/nav/nav_candidate.hpp"
#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {

struct GoalSelectorConfig {
  double stickiness_radius_m = 0.5;
  float stickiness_tolerance = 0.01f;
  int stuck_frames = 10;               ///< Frames without progress before blacklisting the goal.
  double progress_epsilon_m = 0.05;    ///< Distance gain or translation that counts as progress.
  double progress_epsilon_rad = 0.05;  ///< Rotation that counts as progress (turning in place).
  double blacklist_radius_m = 0.5;
  float revisit_penalty = 0.05f;  ///< Score handicap of a recently abandoned goal.
  int history_size = 4;           ///< Abandoned goals remembered (<= kMaxHistory).
  int max_revisits = 3;           ///< Abandonments of the same place before blacklisting.

  static constexpr int kMaxHistory = 16;
  static constexpr int kMaxBlacklist = 256;  ///< Oldest entries are overwritten beyond this.

  Status validate() const;
  std::string describe() const;
};

enum class GoalChange : std::uint8_t {
  kNone,  ///< No goal before, none now.
  kKept,  ///< Same goal (stickiness).
  kNew,   ///< A different goal than before (or the first one).
  kLost,  ///< Had a goal, no candidate left.
};

struct GoalDecision {
  std::optional<NavCandidate> goal;  ///< Empty: no candidate left.
  GoalChange change = GoalChange::kNone;
  bool blacklisted_stuck = false;  ///< The previous goal was blacklisted in this call.
  int eligible_candidates = 0;     ///< Candidates after the blacklist filter.
};

/// The places a search must not go to for the rest of a query (see the file comment): rejected
/// places, each with its radius (at least kMinRejectedRadiusM), and visited search goals (within
/// kVisitedRadiusM). NOT thread safe. Room for kReserved of each is reserved up front; beyond that
/// an addition allocates (nothing is forgotten).
class GoalExclusions {
 public:
  static constexpr double kMinRejectedRadiusM = 0.5;
  static constexpr double kVisitedRadiusM = 0.5;
  static constexpr std::size_t kReserved = 64;

  GoalExclusions();
  /// Excludes the disc of max(radius_m, kMinRejectedRadiusM) around place. kInvalidArgument if
  /// not finite (nothing changes).
  Status reject(const Waypoint& place, double radius_m);
  /// Excludes a reached search goal until clearVisited(). kInvalidArgument if not finite.
  Status visit(const Waypoint& goal);
  /// The search restarts (the searched map C was reset): visited goals are open again, rejected
  /// places stay rejected.
  void clearVisited() noexcept { visited_.clear(); }
  /// New query: nothing excluded.
  void clear() noexcept;

  bool nearRejected(double x_m, double y_m) const noexcept;
  /// Rejected or visited.
  bool excluded(double x_m, double y_m) const noexcept;
  bool excluded(const NavCandidate& c) const noexcept { return excluded(c.x_m, c.y_m); }
  std::size_t rejectedCount() const noexcept { return rejected_.size(); }
  std::size_t visitedCount() const noexcept { return visited_.size(); }

 private:
  struct Disc {
    Waypoint place;
    double radius_m = 0.0;
  };
  std::vector<Disc> rejected_;
  std::vector<Waypoint> visited_;
};

/// NOT thread safe. Fixed-capacity state: select() does not allocate.
class GoalSelector {
 public:
  /// The default config; setConfig() sets another (a bad one is an error, never replaced).
  GoalSelector();
  /// Replaces the config and calls reset(); kInvalidArgument (nothing changes) if invalid.
  Status setConfig(const GoalSelectorConfig& config);
  const GoalSelectorConfig& config() const noexcept { return config_; }

  /// One selection step. Candidates with non-finite positions or scores are ignored. A non-finite
  /// agent pose gives kInvalidArgument and changes nothing.
  Expected<GoalDecision> select(std::span<const NavCandidate> candidates,
                                const Pose2D& agent) noexcept;

  /// Blacklists a place (e.g. a validation rejected the object there). Candidates within
  /// radius_m (blacklist_radius_m if radius_m <= 0) are ignored until reset(). Drops the current
  /// goal if it lies inside. kInvalidArgument if not finite.
  Status blacklist(double x_m, double y_m, double radius_m = 0.0) noexcept;
  bool isBlacklisted(double x_m, double y_m) const noexcept;
  int blacklistSize() const noexcept { return blacklist_count_; }

  /// The search goal under the mission's exclusions (the one rule, see the file comment): the
  /// index of candidates[chosen_index] (the select stage's choice; -1 or out of range: none)
  /// unless it is excluded, else the index of the highest-scoring candidate not excluded (the
  /// first of equal scores), else -1. Pure; does not allocate.
  static int resolve(std::span<const NavCandidate> candidates, int chosen_index,
                     const GoalExclusions& exclusions) noexcept;
  /// Candidates not excluded (what the mission state machine counts as eligible).
  static int eligibleCount(std::span<const NavCandidate> candidates,
                           const GoalExclusions& exclusions) noexcept;

  /// New query: no goal, empty history and blacklist.
  void reset() noexcept;
  const std::optional<NavCandidate>& currentGoal() const noexcept { return goal_; }
  int framesWithoutProgress() const noexcept { return frames_without_progress_; }

 private:
  struct Place {
    double x_m = 0.0;
    double y_m = 0.0;
    double radius_m = 0.0;
    int count = 0;
  };
  void abandonGoal() noexcept;
  bool nearRecent(const NavCandidate& c) const noexcept;

  GoalSelectorConfig config_;
  std::optional<NavCandidate> goal_;
  double best_distance_m_ = 0.0;
  std::optional<Pose2D> last_pose_;  ///< Agent pose at the previous select().
  int frames_without_progress_ = 0;
  std::array<Place, GoalSelectorConfig::kMaxHistory> history_{};
  int history_count_ = 0;
  int history_next_ = 0;
  std::array<Place, GoalSelectorConfig::kMaxBlacklist> blacklist_{};
  int blacklist_count_ = 0;
  int blacklist_next_ = 0;
};

}  // namespace divnav::nav
