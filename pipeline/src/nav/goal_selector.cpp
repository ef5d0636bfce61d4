#include "divnav/nav/goal_selector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "divnav/nav/pose_2d.hpp"

namespace divnav::nav {
namespace {

bool finiteCandidate(const NavCandidate& c) {
  return std::isfinite(c.x_m) && std::isfinite(c.y_m) && std::isfinite(c.score);
}

}  // namespace

Status GoalSelectorConfig::validate() const {
  auto nonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonNegative(stickiness_radius_m) || !nonNegative(stickiness_tolerance) ||
      !nonNegative(progress_epsilon_m) || !nonNegative(progress_epsilon_rad) ||
      !nonNegative(blacklist_radius_m) || !nonNegative(revisit_penalty)) {
    return {ErrorCode::kInvalidArgument,
            "goal selector radii, tolerance, epsilon and penalty must be finite and >= 0"};
  }
  if (stuck_frames < 1) return {ErrorCode::kInvalidArgument, "stuck_frames must be >= 1"};
  if (history_size < 0 || history_size > kMaxHistory) {
    return {ErrorCode::kInvalidArgument,
            "history_size must be in [0, " + std::to_string(kMaxHistory) + "]"};
  }
  if (max_revisits < 1) return {ErrorCode::kInvalidArgument, "max_revisits must be >= 1"};
  return Status::ok();
}

std::string GoalSelectorConfig::describe() const {
  std::ostringstream s;
  s << "goal selector: stickiness " << stickiness_radius_m << " m / -" << stickiness_tolerance
    << ", stuck after " << stuck_frames << " frames (eps " << progress_epsilon_m
    << " m), blacklist radius " << blacklist_radius_m << " m, revisit penalty " << revisit_penalty
    << " over the last " << history_size << " goals, blacklist after " << max_revisits
    << " revisits";
  return s.str();
}

GoalExclusions::GoalExclusions() {
  rejected_.reserve(kReserved);
  visited_.reserve(kReserved);
}

Status GoalExclusions::reject(const Waypoint& place, double radius_m) {
  if (!std::isfinite(place.x_m) || !std::isfinite(place.y_m) || !std::isfinite(radius_m)) {
    return {ErrorCode::kInvalidArgument, "rejected place or radius is not finite"};
  }
  rejected_.push_back({place, std::max(radius_m, kMinRejectedRadiusM)});
  return Status::ok();
}

Status GoalExclusions::visit(const Waypoint& goal) {
  if (!std::isfinite(goal.x_m) || !std::isfinite(goal.y_m)) {
    return {ErrorCode::kInvalidArgument, "visited goal is not finite"};
  }
  visited_.push_back(goal);
  return Status::ok();
}

void GoalExclusions::clear() noexcept {
  rejected_.clear();
  visited_.clear();
}

bool GoalExclusions::nearRejected(double x_m, double y_m) const noexcept {
  for (const Disc& r : rejected_) {
    if (distanceM(x_m, y_m, r.place.x_m, r.place.y_m) <= r.radius_m) return true;
  }
  return false;
}

bool GoalExclusions::excluded(double x_m, double y_m) const noexcept {
  if (nearRejected(x_m, y_m)) return true;
  for (const Waypoint& v : visited_) {
    if (distanceM(x_m, y_m, v.x_m, v.y_m) <= kVisitedRadiusM) return true;
  }
  return false;
}

int GoalSelector::resolve(std::span<const NavCandidate> candidates, int chosen_index,
                          const GoalExclusions& exclusions) noexcept {
  if (chosen_index >= 0 && static_cast<std::size_t>(chosen_index) < candidates.size() &&
      !exclusions.excluded(candidates[static_cast<std::size_t>(chosen_index)])) {
    return chosen_index;
  }
  int best = -1;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (exclusions.excluded(candidates[i])) continue;
    if (best < 0 || candidates[i].score > candidates[static_cast<std::size_t>(best)].score) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

int GoalSelector::eligibleCount(std::span<const NavCandidate> candidates,
                                const GoalExclusions& exclusions) noexcept {
  int n = 0;
  for (const NavCandidate& c : candidates) n += exclusions.excluded(c) ? 0 : 1;
  return n;
}

GoalSelector::GoalSelector() = default;

Status GoalSelector::setConfig(const GoalSelectorConfig& config) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  reset();
  return Status::ok();
}

void GoalSelector::reset() noexcept {
  goal_.reset();
  best_distance_m_ = 0.0;
  last_pose_.reset();
  frames_without_progress_ = 0;
  history_count_ = history_next_ = 0;
  blacklist_count_ = blacklist_next_ = 0;
}

bool GoalSelector::isBlacklisted(double x_m, double y_m) const noexcept {
  for (int k = 0; k < blacklist_count_; ++k) {
    const Place& p = blacklist_[k];
    if (distanceM(x_m, y_m, p.x_m, p.y_m) <= p.radius_m) return true;
  }
  return false;
}

Status GoalSelector::blacklist(double x_m, double y_m, double radius_m) noexcept {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(radius_m)) {
    return {ErrorCode::kInvalidArgument, "blacklist point is not finite"};
  }
  Place& p = blacklist_[blacklist_next_];
  p = {x_m, y_m, radius_m > 0.0 ? radius_m : config_.blacklist_radius_m, 1};
  blacklist_next_ = (blacklist_next_ + 1) % GoalSelectorConfig::kMaxBlacklist;
  if (blacklist_count_ < GoalSelectorConfig::kMaxBlacklist) ++blacklist_count_;
  if (goal_ && isBlacklisted(goal_->x_m, goal_->y_m)) goal_.reset();
  return Status::ok();
}

bool GoalSelector::nearRecent(const NavCandidate& c) const noexcept {
  for (int k = 0; k < history_count_; ++k) {
    const Place& p = history_[k];
    if (distanceM(c.x_m, c.y_m, p.x_m, p.y_m) <= config_.stickiness_radius_m) return true;
  }
  return false;
}

void GoalSelector::abandonGoal() noexcept {
  if (!goal_) return;
  const NavCandidate g = *goal_;
  goal_.reset();
  if (config_.history_size == 0) return;
  for (int k = 0; k < history_count_; ++k) {
    Place& p = history_[k];
    if (distanceM(g.x_m, g.y_m, p.x_m, p.y_m) <= config_.stickiness_radius_m) {
      if (++p.count >= config_.max_revisits) {
        (void)blacklist(g.x_m, g.y_m);
        p.count = 0;
      }
      return;
    }
  }
  history_[history_next_] = {g.x_m, g.y_m, config_.stickiness_radius_m, 1};
  history_next_ = (history_next_ + 1) % config_.history_size;
  if (history_count_ < config_.history_size) ++history_count_;
  if (config_.max_revisits <= 1) (void)blacklist(g.x_m, g.y_m);
}

Expected<GoalDecision> GoalSelector::select(std::span<const NavCandidate> candidates,
                                            const Pose2D& agent) noexcept {
  if (!agent.isFinite()) return Status{ErrorCode::kInvalidArgument, "agent pose is not finite"};
  const double agent_x_m = agent.x_m, agent_y_m = agent.y_m;
  bool moved = false;
  if (last_pose_) {
    moved =
        distanceM(agent_x_m, agent_y_m, last_pose_->x_m, last_pose_->y_m) >=
            config_.progress_epsilon_m ||
        std::abs(wrapAngleRad(agent.yaw_rad - last_pose_->yaw_rad)) >= config_.progress_epsilon_rad;
  }
  last_pose_ = agent;
  GoalDecision decision;
  const bool had_goal = goal_.has_value();
  auto eligible = [&](const NavCandidate& c) {
    return finiteCandidate(c) && !isBlacklisted(c.x_m, c.y_m);
  };
  for (const NavCandidate& c : candidates) decision.eligible_candidates += eligible(c) ? 1 : 0;

  // Progress on the current goal.
  if (goal_) {
    const double d = distanceM(agent_x_m, agent_y_m, goal_->x_m, goal_->y_m);
    const bool closer = d < best_distance_m_ - config_.progress_epsilon_m;
    if (closer) best_distance_m_ = d;
    if (closer || moved) {
      frames_without_progress_ = 0;
    } else if (++frames_without_progress_ >= config_.stuck_frames) {
      (void)blacklist(goal_->x_m, goal_->y_m);
      goal_.reset();
      decision.blacklisted_stuck = true;
    }
  }

  // Stickiness.
  if (goal_) {
    const NavCandidate* keep = nullptr;
    double keep_d = std::numeric_limits<double>::infinity();
    for (const NavCandidate& c : candidates) {
      if (!eligible(c)) continue;
      const double d = distanceM(c.x_m, c.y_m, goal_->x_m, goal_->y_m);
      if (d <= config_.stickiness_radius_m &&
          c.score >= goal_->score - config_.stickiness_tolerance && d < keep_d) {
        keep = &c;
        keep_d = d;
      }
    }
    if (keep) {
      // A goal that moved (a receding frontier) gets a new distance baseline, so following it
      // counts as progress in the next frame.
      if (keep_d > config_.progress_epsilon_m) {
        best_distance_m_ = distanceM(agent_x_m, agent_y_m, keep->x_m, keep->y_m);
      }
      goal_ = *keep;
      decision.goal = goal_;
      decision.change = GoalChange::kKept;
      return decision;
    }
    abandonGoal();
  }

  // Greedy choice with the revisit handicap.
  const NavCandidate* best = nullptr;
  float best_score = -std::numeric_limits<float>::infinity();
  for (const NavCandidate& c : candidates) {
    if (!eligible(c)) continue;
    const float s = nearRecent(c) ? c.score - config_.revisit_penalty : c.score;
    if (s > best_score) {
      best_score = s;
      best = &c;
    }
  }
  if (!best) {
    decision.change = had_goal ? GoalChange::kLost : GoalChange::kNone;
    return decision;
  }
  goal_ = *best;
  best_distance_m_ = distanceM(agent_x_m, agent_y_m, best->x_m, best->y_m);
  frames_without_progress_ = 0;
  decision.goal = goal_;
  decision.change = GoalChange::kNew;
  return decision;
}

}  // namespace divnav::nav
