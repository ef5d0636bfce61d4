#include "divnav/nav/mission_state_machine.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace divnav::nav {
namespace {

MapDetection det(double x, double y, float score, float s_comb) {
  MapDetection d;
  d.x_m = x;
  d.y_m = y;
  d.detector_score = score;
  d.s_comb = s_comb;
  return d;
}

struct Driver {
  MissionStateMachine sm;
  std::vector<MapDetection> detections;
  MissionInput in;
  explicit Driver(MissionConfig cfg = {}) : sm(cfg) {
    in.candidate_count = 5;
    in.consensus_threshold = 0.5f;
  }
  MissionOutput step() {
    in.detections = detections;
    auto out = sm.step(in);
    EXPECT_TRUE(out.hasValue()) << out.status().toString();
    in.verdict.reset();
    in.approach_blocked = false;
    return out.hasValue() ? *out : MissionOutput{};
  }
};

TEST(MissionStateMachine, FullSuccessfulQuery) {
  Driver d;
  EXPECT_EQ(d.sm.state(), MissionState::kIdle);
  ASSERT_TRUE(d.sm.begin(2).isOk());
  auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_TRUE(out.reset_checked);  // First step of a query.
  EXPECT_EQ(out.query_index, 0);
  out = d.step();
  EXPECT_FALSE(out.reset_checked);
  // A passing detection 2 m away: approach it.
  d.detections = {det(2.0, 0.0, 0.9f, 0.7f)};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kApproaching);
  ASSERT_TRUE(out.has_target);
  EXPECT_DOUBLE_EQ(out.target.x_m, 2.0);
  d.detections.clear();
  d.in.pose = {1.0, 0.0, 0.0};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kApproaching);
  // Within 0.5 m: validate.
  d.in.pose = {1.6, 0.0, 0.0};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kValidating);
  EXPECT_TRUE(out.request_validation);
  const std::uint32_t id = out.validation_request_id;
  out = d.step();  // Waiting: no new request.
  EXPECT_EQ(out.state, MissionState::kValidating);
  EXPECT_FALSE(out.request_validation);
  // A stale verdict is ignored.
  d.in.verdict = ValidationVerdict{id + 7, true};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kValidating);
  d.in.verdict = ValidationVerdict{id, true};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kFound);
  EXPECT_TRUE(out.call_found);
  // Terminal for this query until nextQuery().
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kFound);
  EXPECT_FALSE(out.call_found);
  EXPECT_FALSE(d.sm.resetPending());
  ASSERT_TRUE(d.sm.nextQuery().isOk());
  EXPECT_TRUE(d.sm.resetPending());
  out = d.step();
  EXPECT_FALSE(d.sm.resetPending());
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_EQ(out.query_index, 1);
  EXPECT_TRUE(out.reset_checked);
  EXPECT_EQ(out.steps_in_query, 1);
}

TEST(MissionStateMachine, DetectionsMustPassTheDetectorAndTheConsensusGate) {
  Driver d;
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(2, 0, 0.4f, 0.9f)};  // Detector below 0.5.
  EXPECT_EQ(d.step().state, MissionState::kSearching);
  d.detections = {det(2, 0, 0.9f, 0.45f)};  // S_comb below the threshold 0.5.
  EXPECT_EQ(d.step().state, MissionState::kSearching);
  d.in.consensus_threshold.reset();  // No threshold yet: nothing passes.
  d.detections = {det(2, 0, 0.9f, 0.9f)};
  EXPECT_EQ(d.step().state, MissionState::kSearching);
  d.in.consensus_threshold = 0.5f;
  // Two passing: the higher S_comb wins.
  d.detections = {det(2, 0, 0.99f, 0.6f), det(-3, 1, 0.6f, 0.8f)};
  const auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kApproaching);
  EXPECT_DOUBLE_EQ(out.target.x_m, -3.0);
}

TEST(MissionStateMachine, DetectionWithinRadiusGoesStraightToValidation) {
  Driver d;
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(0.3, 0.0, 0.9f, 0.9f)};
  const auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kValidating);
  EXPECT_TRUE(out.request_validation);
}

TEST(MissionStateMachine, ACloserSightingRefinesTheApproachTarget) {
  Driver d;
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(3.0, 0.0, 0.9f, 0.9f)};  // first sighting, far away
  auto out = d.step();
  ASSERT_EQ(out.state, MissionState::kApproaching);
  d.detections.clear();
  // At 2.55 m: 0.45 m from the first sighting, but the object is really at 3.2.
  d.in.pose = {2.55, 0.0, 0.0};
  d.in.refined_target = Waypoint{3.2, 0.0};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kApproaching);  // 0.65 m from the refined target
  EXPECT_DOUBLE_EQ(out.target.x_m, 3.2);
  d.in.refined_target = Waypoint{std::numeric_limits<double>::quiet_NaN(), 0.0};  // ignored
  out = d.step();
  EXPECT_DOUBLE_EQ(out.target.x_m, 3.2);
  d.in.refined_target.reset();
  d.in.pose = {2.75, 0.0, 0.0};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kValidating);
  // Not approaching any more: a refinement changes nothing.
  d.in.refined_target = Waypoint{9.0, 9.0};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kValidating);
  EXPECT_DOUBLE_EQ(out.target.x_m, 3.2);
}

TEST(MissionStateMachine, RejectionMarksThePlaceAndIgnoresItsDetections) {
  Driver d;
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(0.3, 0.0, 0.9f, 0.9f)};
  auto out = d.step();
  ASSERT_EQ(out.state, MissionState::kValidating);
  d.detections.clear();
  d.in.verdict = ValidationVerdict{out.validation_request_id, false};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_TRUE(out.mark_searched);
  EXPECT_DOUBLE_EQ(out.searched_place.x_m, 0.3);
  EXPECT_DOUBLE_EQ(out.searched_radius_m, 1.0);
  EXPECT_EQ(d.sm.rejectedCount(), 1);
  // The same object again (0.5 m from the rejected place): ignored. Another one 3 m away: taken.
  d.detections = {det(0.8, 0.0, 0.9f, 0.95f)};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_FALSE(out.mark_searched);
  d.detections = {det(0.8, 0.0, 0.9f, 0.95f), det(3.3, 0.0, 0.9f, 0.6f)};
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kApproaching);
  EXPECT_DOUBLE_EQ(out.target.x_m, 3.3);
}

TEST(MissionStateMachine, ApproachBlockedOrTimedOutIsARejection) {
  MissionConfig cfg;
  cfg.approach_timeout_steps = 3;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(5, 0, 0.9f, 0.9f)};
  ASSERT_EQ(d.step().state, MissionState::kApproaching);
  d.detections.clear();
  d.in.approach_blocked = true;
  auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_TRUE(out.mark_searched);
  d.detections = {det(-5, 0, 0.9f, 0.9f)};
  ASSERT_EQ(d.step().state, MissionState::kApproaching);
  d.detections.clear();
  EXPECT_EQ(d.step().state, MissionState::kApproaching);  // Approach step 1.
  EXPECT_EQ(d.step().state, MissionState::kApproaching);  // 2.
  out = d.step();                                         // 3: timeout.
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_TRUE(out.mark_searched);
  EXPECT_DOUBLE_EQ(out.searched_place.x_m, -5.0);
}

TEST(MissionStateMachine, ValidationTimeoutIsARejectionAndDoesNotUseTheBudget) {
  MissionConfig cfg;
  cfg.validation_timeout_steps = 4;
  cfg.step_budget = 3;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(0.1, 0, 0.9f, 0.9f)};
  auto out = d.step();  // Budgeted step 1 -> validating.
  ASSERT_EQ(out.state, MissionState::kValidating);
  d.detections.clear();
  for (int k = 1; k < 4; ++k) {
    out = d.step();
    EXPECT_EQ(out.state, MissionState::kValidating) << k;
    EXPECT_EQ(out.steps_in_query, 1);
  }
  out = d.step();
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_TRUE(out.mark_searched);
}

// Issue 10, defect 4: as OneMap, no candidate left resets the searched map C and the search goes
// on; only the step budget ends it, and the reason says there was nothing left to search.
TEST(MissionStateMachine, NoCandidateLeftResetsCAndSearchesOn) {
  MissionConfig cfg;
  cfg.no_candidate_patience = 3;
  cfg.step_budget = 20;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(2).isOk());
  d.in.candidate_count = 0;
  EXPECT_FALSE(d.step().no_goal_reset);
  EXPECT_FALSE(d.step().no_goal_reset);
  d.in.candidate_count = 1;  // A candidate reappears: the patience restarts.
  EXPECT_FALSE(d.step().no_goal_reset);
  d.in.candidate_count = 0;
  EXPECT_FALSE(d.step().no_goal_reset);
  EXPECT_FALSE(d.step().no_goal_reset);
  auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_TRUE(out.no_goal_reset);
  EXPECT_EQ(d.sm.checkedResets(), 1);
  // Still nothing: another reset after the patience, never a give-up before the budget.
  int resets = 1;
  for (int k = 7; k <= 20; ++k) {  // steps 7..20; the 20th spends the budget
    out = d.step();
    resets += out.no_goal_reset;
    if (k < 20) {
      EXPECT_EQ(out.state, MissionState::kSearching) << k;
    }
  }
  EXPECT_EQ(resets, 5);  // steps 6, 9, 12, 15, 18
  EXPECT_EQ(d.sm.checkedResets(), resets);
  EXPECT_EQ(out.state, MissionState::kTerminatedNotFound);
  EXPECT_EQ(out.termination, TerminationReason::kNoCandidates);
  EXPECT_STREQ(terminationReasonName(out.termination), "no_candidates");
  // Real-world protocol: the next query is attempted anyway, with its own counts.
  ASSERT_TRUE(d.sm.nextQuery().isOk());
  EXPECT_EQ(d.sm.state(), MissionState::kSearching);
  EXPECT_EQ(d.sm.queryIndex(), 1);
  EXPECT_EQ(d.sm.termination(), TerminationReason::kNone);
  EXPECT_EQ(d.sm.checkedResets(), 0);
}

TEST(MissionStateMachine, AnInvalidConfigIsAnErrorAtBegin) {
  MissionConfig cfg;
  cfg.step_budget = 0;
  MissionStateMachine sm(cfg);
  const Status s = sm.begin(1);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("budget"), std::string::npos) << s.message();
  EXPECT_EQ(sm.state(), MissionState::kIdle);
}

TEST(MissionStateMachine, TerminatesWhenTheStepBudgetIsSpent) {
  MissionConfig cfg;
  cfg.step_budget = 5;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(1).isOk());
  for (int k = 1; k < 5; ++k) EXPECT_EQ(d.step().state, MissionState::kSearching);
  const auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kTerminatedNotFound);
  EXPECT_EQ(out.termination, TerminationReason::kStepBudget);
  EXPECT_EQ(out.steps_in_query, 5);
  // After the last query: complete.
  ASSERT_TRUE(d.sm.nextQuery().isOk());
  EXPECT_EQ(d.sm.state(), MissionState::kComplete);
  EXPECT_FALSE(d.sm.nextQuery().isOk());
  EXPECT_EQ(d.step().state, MissionState::kComplete);
}

TEST(MissionStateMachine, BudgetAlsoEndsAnApproach) {
  MissionConfig cfg;
  cfg.step_budget = 3;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(5, 0, 0.9f, 0.9f)};
  EXPECT_EQ(d.step().state, MissionState::kApproaching);
  d.detections.clear();
  EXPECT_EQ(d.step().state, MissionState::kApproaching);
  const auto out = d.step();
  EXPECT_EQ(out.state, MissionState::kTerminatedNotFound);
  EXPECT_EQ(out.termination, TerminationReason::kApproachTimeout);  // never reached the object
}

TEST(MissionStateMachine, ApproachTimeoutsAreCounted) {
  MissionConfig cfg;
  cfg.approach_timeout_steps = 4;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(5, 0, 0.9f, 0.9f)};
  EXPECT_EQ(d.step().state, MissionState::kApproaching);
  d.detections.clear();
  MissionOutput out;
  for (int k = 0; k < 4; ++k) out = d.step();  // approach steps 1..4: the timeout
  EXPECT_TRUE(out.mark_searched);
  EXPECT_EQ(d.sm.approachTimeouts(), 1);
  d.detections = {det(-5, 0, 0.9f, 0.9f)};
  EXPECT_EQ(d.step().state, MissionState::kApproaching);
  d.in.approach_blocked = true;  // blocked is a rejection but not a timeout
  EXPECT_TRUE(d.step().mark_searched);
  EXPECT_EQ(d.sm.approachTimeouts(), 1);
}

TEST(MissionStateMachine, MultiOnProtocolStopsAfterNotFoundAndAbortEndsTheMission) {
  MissionConfig cfg;
  cfg.continue_after_not_found = false;
  cfg.step_budget = 1;
  Driver d(cfg);
  ASSERT_TRUE(d.sm.begin(3).isOk());
  EXPECT_EQ(d.step().state, MissionState::kTerminatedNotFound);
  EXPECT_FALSE(d.sm.nextQuery().isOk());
  d.sm.abort();
  EXPECT_EQ(d.sm.state(), MissionState::kComplete);
}

TEST(MissionStateMachine, RejectedPlacesAreForgottenAtTheNextQuery) {
  Driver d;
  ASSERT_TRUE(d.sm.begin(2).isOk());
  d.detections = {det(0.1, 0, 0.9f, 0.9f)};
  auto out = d.step();
  d.in.verdict = ValidationVerdict{out.validation_request_id, false};
  d.detections.clear();
  ASSERT_TRUE(d.step().mark_searched);
  d.detections = {det(5.1, 0, 0.9f, 0.9f)};
  d.in.pose = {5.0, 0.0, 0.0};
  out = d.step();
  ASSERT_EQ(out.state, MissionState::kValidating);
  d.in.verdict = ValidationVerdict{out.validation_request_id, true};
  d.detections.clear();
  ASSERT_EQ(d.step().state, MissionState::kFound);
  ASSERT_TRUE(d.sm.nextQuery().isOk());
  EXPECT_EQ(d.sm.rejectedCount(), 0);
  // The object rejected for query 0 may be the answer to query 1.
  d.in.pose = {0.0, 0.0, 0.0};
  d.detections = {det(0.1, 0, 0.9f, 0.9f)};
  EXPECT_EQ(d.step().state, MissionState::kValidating);
}

TEST(MissionStateMachine, BadInputChangesNothing) {
  Driver d;
  EXPECT_FALSE(d.sm.begin(0).isOk());
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.in.pose.x_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(d.sm.step(d.in).status().code(), ErrorCode::kInvalidArgument);
  d.in.pose.x_m = 0.0;
  d.in.candidate_count = -1;
  EXPECT_FALSE(d.sm.step(d.in).hasValue());
  EXPECT_EQ(d.sm.stepsInQuery(), 0);
  EXPECT_FALSE(d.sm.nextQuery().isOk());  // Still searching.
  // Non-finite detections are ignored.
  d.in.candidate_count = 1;
  d.detections = {det(std::numeric_limits<double>::infinity(), 0, 0.9f, 0.9f)};
  EXPECT_EQ(d.step().state, MissionState::kSearching);
  MissionConfig bad;
  bad.step_budget = 0;
  EXPECT_FALSE(bad.validate().isOk());
}

TEST(MissionStateMachine, AGiveUpEndsASearchWithItsReasonButNotAnApproach) {
  for (const TerminationReason reason :
       {TerminationReason::kConstraintNotSatisfied, TerminationReason::kNotUnderstood}) {
    Driver d;
    ASSERT_TRUE(d.sm.begin(2).isOk());
    (void)d.step();
    d.in.give_up = reason;
    const MissionOutput out = d.step();
    EXPECT_EQ(out.state, MissionState::kTerminatedNotFound);
    EXPECT_EQ(out.termination, reason);
    EXPECT_EQ(d.sm.stepsInQuery(), 1);  // the give-up step is not budgeted
    d.in.give_up.reset();
    ASSERT_TRUE(d.sm.nextQuery().isOk());
    EXPECT_EQ(d.sm.termination(), TerminationReason::kNone);
  }
  // Approaching: a give-up is ignored (the approach finishes first); so is a budget reason.
  Driver d;
  ASSERT_TRUE(d.sm.begin(1).isOk());
  d.detections = {det(2.0, 0.0, 0.9f, 0.7f)};
  EXPECT_EQ(d.step().state, MissionState::kApproaching);
  d.detections.clear();
  d.in.give_up = TerminationReason::kConstraintNotSatisfied;
  EXPECT_EQ(d.step().state, MissionState::kApproaching);
  Driver e;
  ASSERT_TRUE(e.sm.begin(1).isOk());
  e.in.give_up = TerminationReason::kStepBudget;
  EXPECT_EQ(e.step().state, MissionState::kSearching);
}

}  // namespace
}  // namespace divnav::nav
