#include "divnav/nav/goal_selector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace divnav::nav {
namespace {

NavCandidate cand(double x, double y, float score,
                  CandidateSource source = CandidateSource::kFrontier) {
  NavCandidate c;
  c.source = source;
  c.x_m = x;
  c.y_m = y;
  c.score = score;
  return c;
}

GoalDecision selectOk(GoalSelector& sel, const std::vector<NavCandidate>& c, double ax = 0.0,
                      double ay = 0.0) {
  auto d = sel.select(c, Pose2D{ax, ay, 0.0});
  EXPECT_TRUE(d.hasValue());
  return d.hasValue() ? *d : GoalDecision{};
}

TEST(GoalSelector, PicksTheHighestScoreAcrossSources) {
  GoalSelector sel;
  const auto d = selectOk(
      sel, {cand(1, 0, 1.2f), cand(3, 0, 1.5f, CandidateSource::kCluster), cand(0, 2, 1.4f)});
  ASSERT_TRUE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kNew);
  EXPECT_EQ(d.goal->source, CandidateSource::kCluster);
  EXPECT_DOUBLE_EQ(d.goal->x_m, 3.0);
  EXPECT_EQ(d.eligible_candidates, 3);
}

TEST(GoalSelector, KeepsTheGoalWhileItsScoreHoldsWithinTolerance) {
  GoalSelector sel;
  selectOk(sel, {cand(5, 0, 1.50f), cand(0, 5, 1.40f)});
  // A better candidate appears, but the current goal moved 0.3 m and dropped only 0.009.
  auto d = selectOk(sel, {cand(5.3, 0, 1.491f), cand(0, 5, 1.90f)}, 0.5, 0.0);
  ASSERT_TRUE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kKept);
  EXPECT_DOUBLE_EQ(d.goal->x_m, 5.3);
  // Next frame it drops by 0.02 below the last score (1.491): switch to the best.
  d = selectOk(sel, {cand(5.3, 0, 1.471f), cand(0, 5, 1.90f)}, 1.0, 0.0);
  ASSERT_TRUE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kNew);
  EXPECT_DOUBLE_EQ(d.goal->y_m, 5.0);
}

TEST(GoalSelector, StickinessNeedsACandidateWithinTheRadius) {
  GoalSelector sel;
  selectOk(sel, {cand(5, 0, 1.5f), cand(0, 5, 1.4f)});
  const auto d = selectOk(sel, {cand(5.6, 0, 1.6f), cand(0, 5, 1.7f)}, 0.5, 0.0);
  ASSERT_TRUE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kNew);
  EXPECT_DOUBLE_EQ(d.goal->y_m, 5.0);
}

TEST(GoalSelector, BlacklistsAGoalAfterStuckFramesWithoutProgress) {
  GoalSelectorConfig cfg;
  cfg.stuck_frames = 10;
  GoalSelector sel;
  ASSERT_TRUE(sel.setConfig(cfg).isOk());
  const std::vector<NavCandidate> c = {cand(5, 0, 1.5f), cand(0, 5, 1.4f)};
  selectOk(sel, c, 0.0, 0.0);  // Goal A, distance 5.
  // Progress for a while: counter stays 0.
  for (int k = 1; k <= 5; ++k) {
    const auto d = selectOk(sel, c, 0.25 * k, 0.0);
    EXPECT_EQ(d.change, GoalChange::kKept);
    EXPECT_EQ(sel.framesWithoutProgress(), 0);
  }
  // Stuck at x = 1.25: frames 1..9 keep the goal, the 10th blacklists it.
  for (int k = 1; k <= 9; ++k) {
    const auto d = selectOk(sel, c, 1.25, 0.0);
    EXPECT_EQ(d.change, GoalChange::kKept) << k;
    EXPECT_FALSE(d.blacklisted_stuck);
  }
  auto d = selectOk(sel, c, 1.25, 0.0);
  EXPECT_TRUE(d.blacklisted_stuck);
  ASSERT_TRUE(d.goal);
  EXPECT_DOUBLE_EQ(d.goal->y_m, 5.0);
  EXPECT_TRUE(sel.isBlacklisted(5.0, 0.0));
  EXPECT_EQ(d.eligible_candidates, 2);  // Counted before the blacklisting of this frame.
  d = selectOk(sel, c, 1.25, 0.0);
  EXPECT_EQ(d.eligible_candidates, 1);
  EXPECT_DOUBLE_EQ(d.goal->y_m, 5.0);
}

TEST(GoalSelector, FollowingARecedingFrontierIsProgress) {
  GoalSelector sel;
  // The frontier stays 2 m ahead of the agent as it explores: 0.25 m per frame, for 30 frames.
  selectOk(sel, {cand(2.0, 0, 1.5f), cand(0, 5, 1.2f)}, 0.0, 0.0);
  for (int k = 1; k <= 30; ++k) {
    const double x = 0.25 * k;
    const auto d = selectOk(sel, {cand(x + 2.0, 0, 1.5f), cand(0, 5, 1.2f)}, x, 0.0);
    ASSERT_TRUE(d.goal);
    EXPECT_EQ(d.change, GoalChange::kKept) << k;
    EXPECT_FALSE(d.blacklisted_stuck) << k;
  }
  // Standing still while the goal stays put is still detected.
  for (int k = 0; k < 10; ++k) selectOk(sel, {cand(9.5, 0, 1.5f), cand(0, 5, 1.2f)}, 7.5, 0.0);
  EXPECT_TRUE(sel.isBlacklisted(9.5, 0.0));
}

TEST(GoalSelector, TurningInPlaceIsProgressStandingStillIsNot) {
  GoalSelector sel;
  const std::vector<NavCandidate> c = {cand(-3, 0, 1.5f), cand(0, 5, 1.2f)};
  ASSERT_TRUE(sel.select(c, Pose2D{0, 0, 0}).hasValue());
  // Twelve 15 deg turns (the goal is behind): never stuck.
  for (int k = 1; k <= 12; ++k) {
    const auto d = sel.select(c, Pose2D{0, 0, k * 15.0 * 3.14159265358979 / 180.0});
    ASSERT_TRUE(d.hasValue());
    EXPECT_FALSE(d->blacklisted_stuck) << k;
    EXPECT_EQ(sel.framesWithoutProgress(), 0);
  }
  // Then the agent does not move at all: blacklisted after 10 frames.
  for (int k = 1; k <= 10; ++k)
    ASSERT_TRUE(sel.select(c, Pose2D{0, 0, 3.14159265358979}).hasValue());
  EXPECT_TRUE(sel.isBlacklisted(-3, 0));
}

TEST(GoalSelector, HysteresisPreventsFlippingBackToARecentGoal) {
  GoalSelectorConfig cfg;
  cfg.revisit_penalty = 0.05f;
  GoalSelector sel;
  ASSERT_TRUE(sel.setConfig(cfg).isOk());
  // A leads, then B leads (A dropped): switch to B.
  auto d = selectOk(sel, {cand(5, 0, 1.50f), cand(0, 5, 1.45f), cand(-5, 0, 1.30f)});
  EXPECT_DOUBLE_EQ(d.goal->x_m, 5.0);
  d = selectOk(sel, {cand(5, 0, 1.40f), cand(0, 5, 1.45f), cand(-5, 0, 1.30f)});
  EXPECT_DOUBLE_EQ(d.goal->y_m, 5.0);
  // B drops; A is back slightly ahead of a fresh candidate C, but within the penalty: go to C.
  d = selectOk(sel, {cand(5, 0, 1.46f), cand(0, 5, 1.20f), cand(-5, 0, 1.43f)});
  ASSERT_TRUE(d.goal);
  EXPECT_DOUBLE_EQ(d.goal->x_m, -5.0);
  // Without the penalty the selector would have flipped back to A.
  GoalSelectorConfig plain = cfg;
  plain.revisit_penalty = 0.0f;
  GoalSelector flip;
  ASSERT_TRUE(flip.setConfig(plain).isOk());
  selectOk(flip, {cand(5, 0, 1.50f), cand(0, 5, 1.45f), cand(-5, 0, 1.30f)});
  selectOk(flip, {cand(5, 0, 1.40f), cand(0, 5, 1.45f), cand(-5, 0, 1.30f)});
  d = selectOk(flip, {cand(5, 0, 1.46f), cand(0, 5, 1.20f), cand(-5, 0, 1.43f)});
  EXPECT_DOUBLE_EQ(d.goal->x_m, 5.0);
}

TEST(GoalSelector, RepeatedAbandonmentOfOnePlaceBlacklistsIt) {
  GoalSelectorConfig cfg;
  cfg.revisit_penalty = 0.0f;
  cfg.max_revisits = 3;
  GoalSelector sel;
  ASSERT_TRUE(sel.setConfig(cfg).isOk());
  // Alternate A and B leading by a clear margin; each switch abandons the other.
  const std::vector<NavCandidate> a_leads = {cand(5, 0, 1.6f), cand(0, 5, 1.3f)};
  const std::vector<NavCandidate> b_leads = {cand(5, 0, 1.3f), cand(0, 5, 1.6f)};
  selectOk(sel, a_leads);
  int flips = 0;
  for (int k = 0; k < 10 && !sel.isBlacklisted(5, 0); ++k) {
    selectOk(sel, (k % 2 == 0) ? b_leads : a_leads);
    ++flips;
  }
  EXPECT_TRUE(sel.isBlacklisted(5, 0));
  EXPECT_EQ(flips, 5);  // A abandoned at flips 1, 3, 5.
  // A is ignored now even when it scores highest; B (the current goal) is kept.
  const auto d = selectOk(sel, {cand(5, 0, 1.9f), cand(0, 5, 1.6f)});
  ASSERT_TRUE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kKept);
  EXPECT_DOUBLE_EQ(d.goal->y_m, 5.0);
}

TEST(GoalSelector, ExplicitBlacklistAndResetAndLosingAllCandidates) {
  GoalSelector sel;
  selectOk(sel, {cand(5, 0, 1.5f)});
  ASSERT_TRUE(sel.blacklist(5.1, 0.0, 0.5).isOk());
  EXPECT_FALSE(sel.currentGoal());  // The goal was inside the blacklisted disc.
  auto d = selectOk(sel, {cand(5, 0, 1.5f)});
  EXPECT_FALSE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kNone);
  EXPECT_EQ(d.eligible_candidates, 0);
  sel.reset();
  d = selectOk(sel, {cand(5, 0, 1.5f)});
  ASSERT_TRUE(d.goal);
  d = selectOk(sel, {});
  EXPECT_FALSE(d.goal);
  EXPECT_EQ(d.change, GoalChange::kLost);
}

TEST(GoalSelector, BadInputChangesNothing) {
  GoalSelector sel;
  selectOk(sel, {cand(5, 0, 1.5f)});
  const auto bad = sel.select({}, Pose2D{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  EXPECT_FALSE(bad.hasValue());
  EXPECT_EQ(bad.status().code(), ErrorCode::kInvalidArgument);
  ASSERT_TRUE(sel.currentGoal());
  // Non-finite candidates are ignored.
  const auto d =
      selectOk(sel, {cand(std::numeric_limits<double>::infinity(), 0, 9.0f), cand(5, 0, 1.5f)});
  EXPECT_EQ(d.eligible_candidates, 1);
  EXPECT_DOUBLE_EQ(d.goal->x_m, 5.0);
  EXPECT_FALSE(sel.blacklist(std::nan(""), 0.0).isOk());
  GoalSelectorConfig cfg;
  cfg.history_size = 100;
  EXPECT_FALSE(sel.setConfig(cfg).isOk());
}

TEST(GoalExclusions, RejectedDiscsAndVisitedGoals) {
  GoalExclusions ex;
  EXPECT_FALSE(ex.excluded(0.0, 0.0));
  ASSERT_TRUE(ex.reject({1.0, 0.0}, 1.0).isOk());
  ASSERT_TRUE(ex.reject({-3.0, 0.0}, 0.1).isOk());  // at least kMinRejectedRadiusM
  EXPECT_TRUE(ex.nearRejected(1.9, 0.0));
  EXPECT_FALSE(ex.nearRejected(2.1, 0.0));
  EXPECT_TRUE(ex.nearRejected(-3.0, 0.45));
  ASSERT_TRUE(ex.visit({0.0, 3.0}).isOk());
  EXPECT_TRUE(ex.excluded(cand(0.0, 3.4, 1.0f)));
  EXPECT_FALSE(ex.nearRejected(0.0, 3.4));
  EXPECT_FALSE(ex.excluded(0.0, 3.6));
  // A restarted search opens the visited goals again; rejected places stay.
  ex.clearVisited();
  EXPECT_FALSE(ex.excluded(0.0, 3.0));
  EXPECT_TRUE(ex.excluded(1.0, 0.0));
  EXPECT_EQ(ex.rejectedCount(), 2u);
  ex.clear();
  EXPECT_FALSE(ex.excluded(1.0, 0.0));
  // Bad input changes nothing.
  EXPECT_EQ(ex.reject({std::nan(""), 0.0}, 1.0).code(), ErrorCode::kInvalidArgument);
  EXPECT_FALSE(ex.reject({0.0, 0.0}, std::numeric_limits<double>::infinity()).isOk());
  EXPECT_FALSE(ex.visit({0.0, std::nan("")}).isOk());
  EXPECT_EQ(ex.rejectedCount(), 0u);
  EXPECT_EQ(ex.visitedCount(), 0u);
}

TEST(GoalSelector, ResolveKeepsTheChoiceUnlessExcludedElseTheBestRemaining) {
  const std::vector<NavCandidate> c = {cand(1, 0, 1.2f), cand(3, 0, 1.5f), cand(0, 2, 1.5f),
                                       cand(0, -2, 1.4f)};
  GoalExclusions ex;
  EXPECT_EQ(GoalSelector::resolve(c, 0, ex), 0);  // the select stage's choice, not the best
  EXPECT_EQ(GoalSelector::eligibleCount(c, ex), 4);
  ASSERT_TRUE(ex.reject({1.0, 0.1}, 0.5).isOk());
  EXPECT_EQ(GoalSelector::resolve(c, 0, ex), 1);   // excluded: the best, first of equal scores
  EXPECT_EQ(GoalSelector::resolve(c, -1, ex), 1);  // no choice
  EXPECT_EQ(GoalSelector::resolve(c, 9, ex), 1);   // out of range: no choice
  EXPECT_EQ(GoalSelector::eligibleCount(c, ex), 3);
  ASSERT_TRUE(ex.visit({3.0, 0.0}).isOk());
  ASSERT_TRUE(ex.visit({0.0, 2.0}).isOk());
  EXPECT_EQ(GoalSelector::resolve(c, 1, ex), 3);
  ASSERT_TRUE(ex.reject({0.0, -2.0}, 0.5).isOk());
  EXPECT_EQ(GoalSelector::resolve(c, 3, ex), -1);  // nothing left
  EXPECT_EQ(GoalSelector::eligibleCount(c, ex), 0);
  EXPECT_EQ(GoalSelector::resolve({}, 0, ex), -1);
}

}  // namespace
}  // namespace divnav::nav
