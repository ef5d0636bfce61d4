// MissionController on a hand-made open map: waiting for inputs, a detection that passes the
// consensus filter is approached and validated, a rejected verdict excludes the place (also from
// the search goal in the same step), a chosen-but-excluded candidate gives way to the best
// remaining one, reached goals are visited until C is reset, the C reset request when no
// candidate is left, the artificial obstacle after more than 5 forwards without motion, FOUND
// without validation, and bad input that changes nothing.
#include "divnav/nav/mission_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace divnav::nav {
namespace {

GridGeometry tinyGrid() {
  GridGeometry g;
  g.size_x = 64;  // world [-3.2, 3.2) x [-3.2, 3.2)
  g.size_y = 64;
  g.cell_size_m = 0.1;
  return g;
}

NavCandidate cand(double x, double y, float score) {
  NavCandidate c;
  c.cell = *tinyGrid().cellAt(x, y);
  c.x_m = x;
  c.y_m = y;
  c.score = score;
  return c;
}

FrameDetection det(double x, double y, float score = 0.9f) {
  return FrameDetection{true, x, y, 0.4, score};
}

/// An open, observed map whose S_comb peaks at (peak_x, peak_y): a detection there passes the
/// consensus filter, one elsewhere does not.
class Rig {
 public:
  explicit Rig(MissionControllerConfig cfg = defaults(), int targets = 2) : ctl(cfg) {
    const GridGeometry g = cfg.grid;
    const auto n = static_cast<std::size_t>(g.cellCount());
    navigable.assign(n, 1);
    occupied.assign(n, 0);
    observed.assign(n, 1);
    s_comb.assign(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
      s_comb[i] = 0.05f + 0.1f * static_cast<float>(i % g.size_x) / g.size_x;
    }
    EXPECT_TRUE(ctl.begin(targets).isOk());
    EXPECT_TRUE(ctl.setMap({navigable, occupied, observed}).isOk());
  }
  static MissionControllerConfig defaults() {
    MissionControllerConfig c;
    c.grid = tinyGrid();
    return c;
  }
  void peak(double x, double y) {
    const GridGeometry g = tinyGrid();
    const CellIndex c = *g.cellAt(x, y);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        s_comb[static_cast<std::size_t>(g.linear({c.ix + dx, c.iy + dy}))] = 1.0f;
      }
    }
    ctl.combinedChanged();
  }
  MissionStepOutput step(const std::vector<NavCandidate>& candidates, int chosen,
                         const std::vector<FrameDetection>& detections = {}) {
    MissionStepInput in;
    in.pose = pose;
    in.query_ready = true;
    in.products_ready = true;
    in.candidates = candidates;
    in.chosen_index = chosen;
    in.s_comb = s_comb;
    in.detections = detections;
    auto out = ctl.step(in);
    EXPECT_TRUE(out.hasValue()) << out.status().toString();
    return out.hasValue() ? *out : MissionStepOutput{};
  }
  /// The simulator's discrete motion: 0.25 m forward, 15 deg turns.
  void move(MissionAction a) {
    const double turn = 15.0 * M_PI / 180.0;
    if (a == MissionAction::kMoveForward) {
      pose.x_m += 0.25 * std::cos(pose.yaw_rad);
      pose.y_m += 0.25 * std::sin(pose.yaw_rad);
    } else if (a == MissionAction::kTurnLeft) {
      pose.yaw_rad = wrapAngleRad(pose.yaw_rad + turn);
    } else if (a == MissionAction::kTurnRight) {
      pose.yaw_rad = wrapAngleRad(pose.yaw_rad - turn);
    }
  }
  /// Steps (moving the agent) with the object detected at (x, y) until a validation order comes
  /// out; nullopt after max_steps.
  std::optional<ValidationOrder> approach(double x, double y, int max_steps = 40) {
    const std::vector<NavCandidate> none;
    for (int k = 0; k < max_steps; ++k) {
      const MissionStepOutput out = step(none, -1, {det(x, y)});
      if (out.validation) return out.validation;
      move(out.action);
    }
    return std::nullopt;
  }

  MissionController ctl;
  Pose2D pose{-1.5, 0.0, 0.0};
  std::vector<std::uint8_t> navigable, occupied, observed;
  std::vector<float> s_comb;
};

TEST(MissionController, WaitsForTheQueryAndItsProducts) {
  Rig r;
  MissionStepInput in;
  in.pose = r.pose;
  auto out = r.ctl.step(in);
  ASSERT_TRUE(out.hasValue());
  EXPECT_EQ(out->state, MissionState::kWaiting);
  EXPECT_EQ(out->action, MissionAction::kStop);  // no decomposition yet: stand still
  in.query_ready = true;
  out = r.ctl.step(in);
  ASSERT_TRUE(out.hasValue());
  EXPECT_EQ(out->state, MissionState::kWaiting);
  EXPECT_EQ(out->action, MissionAction::kTurnLeft);  // products missing: look around
  EXPECT_EQ(r.ctl.machine().stepsInQuery(), 0);
}

TEST(MissionController, PassingDetectionIsApproachedThenValidated) {
  Rig r;
  r.peak(0.5, 0.0);
  const MissionStepOutput first = r.step({}, -1, {det(0.5, 0.0)});
  EXPECT_TRUE(first.events.detection_passed);
  EXPECT_EQ(first.state, MissionState::kApproaching);
  EXPECT_EQ(first.action, MissionAction::kMoveForward);
  ASSERT_TRUE(first.plan);
  EXPECT_TRUE(first.plan->is_object);
  EXPECT_EQ(first.held, HeldFrameChange::kHold);  // the object is in this frame
  EXPECT_EQ(first.held_detection, 0);
  EXPECT_FALSE(first.validation);
  r.move(first.action);
  const auto order = r.approach(0.5, 0.0);
  ASSERT_TRUE(order);
  EXPECT_EQ(order->request_id, r.ctl.requestId());
  EXPECT_DOUBLE_EQ(order->x_m, 0.5);
  EXPECT_DOUBLE_EQ(order->z_m, 0.4);
  EXPECT_EQ(order->detection, 0);
  EXPECT_EQ(r.ctl.machine().state(), MissionState::kValidating);
  EXPECT_LE(distanceM(r.pose.x_m, r.pose.y_m, 0.5, 0.0), 0.5);
}

TEST(MissionController, DetectionBelowTheConsensusThresholdIsNotApproached) {
  Rig r;
  r.peak(0.5, 0.0);
  const MissionStepOutput out = r.step({}, -1, {det(-0.5, 1.0)});  // low S_comb there
  EXPECT_FALSE(out.events.detection_passed);
  EXPECT_EQ(out.state, MissionState::kSearching);
}

TEST(MissionController, RejectedVerdictExcludesThePlaceFromTheSearchGoalInTheSameStep) {
  Rig r;
  r.peak(0.5, 0.0);
  const auto order = r.approach(0.5, 0.0);
  ASSERT_TRUE(order);
  r.ctl.receiveVerdict({order->request_id, false});
  // The select stage (which decided before the verdict) still chooses the candidate at the
  // rejected place; the best remaining one is driven to instead, in this very step.
  const std::vector<NavCandidate> c = {cand(0.6, 0.1, 2.0f), cand(-2.0, 2.0, 1.2f),
                                       cand(2.0, -2.0, 1.5f)};
  MissionStepOutput out = r.step(c, 0);
  EXPECT_EQ(out.state, MissionState::kSearching);
  EXPECT_EQ(r.ctl.rejections(), 1u);
  EXPECT_TRUE(r.ctl.exclusions().nearRejected(0.5, 0.0));
  EXPECT_EQ(out.search_goal, 2);
  ASSERT_TRUE(out.plan);
  EXPECT_DOUBLE_EQ(out.plan->goal.x_m, 2.0);
  EXPECT_EQ(out.held, HeldFrameChange::kRelease);
  // Never the rejected place, whatever the select stage chooses, and its detections no longer
  // pass.
  for (int k = 0; k < 10; ++k) {
    r.move(out.action);
    out = r.step(c, 0, {det(0.5, 0.0)});
    EXPECT_FALSE(out.events.detection_passed);
    EXPECT_EQ(out.state, MissionState::kSearching);
    EXPECT_EQ(out.search_goal, 2);
  }
}

TEST(MissionController, ChosenCandidateIsKeptUnlessExcluded) {
  Rig r;
  const std::vector<NavCandidate> c = {cand(-2.0, 2.0, 1.2f), cand(2.0, -2.0, 1.5f)};
  // Not the best, but the select stage's choice (stickiness): kept.
  MissionStepOutput out = r.step(c, 0);
  EXPECT_EQ(out.search_goal, 0);
  EXPECT_NEAR(out.distance_m, distanceM(r.pose.x_m, r.pose.y_m, -2.0, 2.0), 1e-12);
  // No choice (or a bad index): the best one.
  out = r.step(c, -1);
  EXPECT_EQ(out.search_goal, 1);
  out = r.step(c, 7);
  EXPECT_EQ(out.search_goal, 1);
}

TEST(MissionController, AReachedGoalIsVisitedUntilTheSearchRestarts) {
  MissionControllerConfig cfg = Rig::defaults();
  cfg.look_around_turns = 4;
  Rig r(cfg);
  const std::vector<NavCandidate> c = {cand(-1.45, 0.0, 1.5f)};  // where the agent stands
  for (int k = 0; k < 4; ++k) {
    const MissionStepOutput out = r.step(c, 0);
    EXPECT_EQ(out.search_goal, 0);
    EXPECT_EQ(out.action, MissionAction::kTurnLeft);  // looking around
  }
  EXPECT_EQ(r.ctl.exclusions().visitedCount(), 1u);
  // The only candidate is visited: none eligible, so after no_candidate_patience steps C is
  // reset and the visited goal is open again.
  MissionStepOutput out;
  int steps = 0;
  do {
    out = r.step(c, 0);
    ++steps;
  } while (!out.events.search_reset && steps < 10);
  EXPECT_TRUE(out.events.search_reset);
  EXPECT_EQ(steps, cfg.mission.no_candidate_patience);
  EXPECT_EQ(r.ctl.checkedResets(), 1u);
  EXPECT_EQ(r.ctl.exclusions().visitedCount(), 0u);
  EXPECT_EQ(out.search_goal, 0);
}

TEST(MissionController, NoCandidateLeftAsksForACReset) {
  Rig r;
  const int patience = r.ctl.config().mission.no_candidate_patience;
  for (int k = 1; k <= patience; ++k) {
    const MissionStepOutput out = r.step({}, -1);
    EXPECT_EQ(out.action, MissionAction::kTurnLeft);
    EXPECT_EQ(out.search_goal, -1);
    EXPECT_EQ(out.events.search_reset, k == patience);
  }
  EXPECT_EQ(r.ctl.checkedResets(), 1u);
  EXPECT_EQ(r.ctl.machine().checkedResets(), 1);
}

TEST(MissionController, MoreThanFiveForwardsWithoutMotionAddAnObstacle) {
  Rig r;
  const std::vector<NavCandidate> c = {cand(2.5, 0.0, 1.5f)};
  for (int k = 1; k <= 7; ++k) {
    const MissionStepOutput out = r.step(c, 0);  // the agent does not move
    if (k < 7) {
      EXPECT_EQ(out.action, MissionAction::kMoveForward) << k;
      EXPECT_FALSE(out.events.obstacle_added) << k;
    } else {
      EXPECT_TRUE(out.events.obstacle_added);
      ASSERT_TRUE(out.plan);  // replanned around it
      EXPECT_EQ(out.plan->error, PlanError::kNone);
    }
  }
  EXPECT_EQ(r.ctl.obstacleCount(), 1u);
  // A forward that moves the agent is no sign of being stuck.
  Rig moving;
  for (int k = 0; k < 8; ++k) {
    const MissionStepOutput out = moving.step(c, 0);
    EXPECT_FALSE(out.events.obstacle_added);
    moving.move(out.action);
  }
  EXPECT_EQ(moving.ctl.obstacleCount(), 0u);
}

TEST(MissionController, WithoutValidationTheApproachedDetectionIsFound) {
  MissionControllerConfig cfg = Rig::defaults();
  cfg.validate_before_found = false;
  Rig r(cfg);
  r.peak(0.5, 0.0);
  MissionStepOutput out;
  int k = 0;
  for (; k < 40; ++k) {
    out = r.step({}, -1, {det(0.5, 0.0)});
    EXPECT_FALSE(out.validation);
    if (out.state == MissionState::kFound) break;
    r.move(out.action);
  }
  ASSERT_EQ(out.state, MissionState::kFound);
  EXPECT_EQ(r.ctl.found(), 1);
  EXPECT_GE(out.distance_m, 0.0);
  // The next observation starts the next target (its inputs are not here yet: wait).
  out = r.step({}, -1);
  EXPECT_TRUE(out.target_started);
  EXPECT_EQ(r.ctl.targetIndex(), 1);
  EXPECT_EQ(out.state, MissionState::kWaiting);
  EXPECT_EQ(out.action, MissionAction::kStop);
  EXPECT_EQ(r.ctl.rejections(), 0u);
}

TEST(MissionController, AfterTheLastTargetEverythingStops) {
  MissionControllerConfig cfg = Rig::defaults();
  cfg.validate_before_found = false;
  Rig r(cfg, 1);
  r.peak(0.5, 0.0);
  MissionStepOutput out;
  for (int k = 0; k < 40 && out.state != MissionState::kFound; ++k) {
    out = r.step({}, -1, {det(0.5, 0.0)});
    r.move(out.action);
  }
  ASSERT_EQ(out.state, MissionState::kFound);
  out = r.step({}, -1);
  EXPECT_EQ(out.state, MissionState::kComplete);
  EXPECT_TRUE(r.ctl.finished());
  EXPECT_FALSE(out.target_started);
}

TEST(MissionController, BadInputChangesNothing) {
  MissionController idle(Rig::defaults());
  EXPECT_FALSE(idle.step(MissionStepInput{}).hasValue());  // before begin()
  std::vector<std::uint8_t> small(10, 1);
  EXPECT_FALSE(idle.setMap({small, small, small}).isOk());

  Rig r;
  const std::vector<NavCandidate> c = {cand(2.0, 0.0, 1.5f)};
  (void)r.step(c, 0);
  const int steps = r.ctl.machine().stepsInQuery();
  MissionStepInput in;
  in.pose = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  in.query_ready = in.products_ready = true;
  in.candidates = c;
  in.s_comb = r.s_comb;
  auto bad = r.ctl.step(in);
  ASSERT_FALSE(bad.hasValue());
  EXPECT_EQ(bad.status().code(), ErrorCode::kInvalidArgument);
  in.pose = r.pose;
  in.s_comb = std::span<const float>(r.s_comb).first(5);
  bad = r.ctl.step(in);
  ASSERT_FALSE(bad.hasValue());
  EXPECT_EQ(bad.status().code(), ErrorCode::kSizeMismatch);
  EXPECT_EQ(r.ctl.machine().stepsInQuery(), steps);
  EXPECT_EQ(r.ctl.setMap({small, small, small}).code(), ErrorCode::kSizeMismatch);
  EXPECT_TRUE(r.ctl.hasMap());
  EXPECT_FALSE(idle.begin(0).isOk());
  MissionControllerConfig cfg = Rig::defaults();
  cfg.consensus_top_percent = 0.0;
  MissionController broken(cfg);
  EXPECT_FALSE(broken.begin(1).isOk());
}

// Issue 17: an instruction no explored place meets ends with kConstraintNotSatisfied once the map
// stopped growing, the evidence settled and its gap is wide; each condition alone is not enough.
struct UnsatRun {
  int ended_at = -1;  ///< Deciding step at which the query ended, -1 if it did not.
  TerminationReason reason = TerminationReason::kNone;
};

UnsatRun runUnsat(bool enabled, float level, float peak, bool growing, bool level_moves,
                  bool with_evidence = true) {
  MissionControllerConfig cfg = Rig::defaults();
  cfg.unsatisfiable.enabled = enabled;
  cfg.unsatisfiable.window_steps = 10;
  cfg.unsatisfiable.min_steps = 15;
  cfg.unsatisfiable.margin = 0.2f;
  cfg.mission.step_budget = 200;
  Rig r(cfg, 1);
  const std::vector<NavCandidate> goals = {cand(2.0, 2.0, 1.1f)};
  const auto n = r.observed.size();
  r.observed.assign(n, 0);
  for (int k = 0; k < 60; ++k) {
    // The observed area: all of it from the start, or one more row of cells per step.
    const std::size_t seen = growing ? std::min(n, static_cast<std::size_t>(64 * (k + 1))) : n;
    std::fill(r.observed.begin(), r.observed.begin() + static_cast<std::ptrdiff_t>(seen), 1);
    EXPECT_TRUE(r.ctl.setMap({r.navigable, r.occupied, r.observed}).isOk());
    MissionStepInput in;
    in.pose = r.pose;
    in.query_ready = true;
    in.products_ready = true;
    in.candidates = goals;
    in.chosen_index = 0;
    in.s_comb = r.s_comb;
    if (with_evidence) {
      in.satisfaction =
          MissionStepInput::Satisfaction{level + (level_moves ? 0.01f * k : 0.0f), peak};
    }
    auto out = r.ctl.step(in);
    EXPECT_TRUE(out.hasValue());
    if (!out.hasValue()) return {};
    if (out->state == MissionState::kTerminatedNotFound) {
      return {k, out->termination};
    }
    r.move(out->action);
  }
  return {};
}

TEST(MissionController, AnUnsatisfiableInstructionEndsWithTheReasonOnceTheMapSettled) {
  const UnsatRun run = runUnsat(true, 0.8f, 0.5f, false, false);
  EXPECT_EQ(run.reason, TerminationReason::kConstraintNotSatisfied);
  // Not before min_steps budgeted steps, and not before the window is full.
  EXPECT_GE(run.ended_at, 14);
  EXPECT_LE(run.ended_at, 16);
}

TEST(MissionController, NoUnsatisfiableVerdictWithoutEveryCondition) {
  EXPECT_EQ(runUnsat(false, 0.8f, 0.5f, false, false).ended_at, -1);        // DIV-Nav as published
  EXPECT_EQ(runUnsat(true, 0.8f, 0.65f, false, false).ended_at, -1);        // gap 0.15 < margin
  EXPECT_EQ(runUnsat(true, 0.8f, 0.5f, true, false).ended_at, -1);          // the map still grows
  EXPECT_EQ(runUnsat(true, 0.4f, 0.1f, false, true).ended_at, -1);          // the level still moves
  EXPECT_EQ(runUnsat(true, 0.8f, 0.5f, false, false, false).ended_at, -1);  // nothing stated
}

TEST(MissionController, ANotUnderstoodInstructionEndsAtOnceWithoutProducts) {
  MissionControllerConfig cfg = Rig::defaults();
  cfg.mission.continue_after_not_found = true;
  Rig r(cfg, 2);
  MissionStepInput in;
  in.pose = r.pose;
  in.query_ready = true;
  in.not_understood = true;  // no products: none come for it
  auto out = r.ctl.step(in);
  ASSERT_TRUE(out.hasValue());
  EXPECT_EQ(out->state, MissionState::kTerminatedNotFound);
  EXPECT_EQ(out->termination, TerminationReason::kNotUnderstood);
  EXPECT_EQ(out->action, MissionAction::kStop);
  EXPECT_EQ(r.ctl.machine().stepsInQuery(), 0);
  out = r.ctl.step(in);  // the next target starts
  ASSERT_TRUE(out.hasValue());
  EXPECT_TRUE(out->target_started);
  EXPECT_EQ(r.ctl.targetIndex(), 1);
}

TEST(MissionController, BadUnsatisfiableConfigIsRefused) {
  MissionControllerConfig cfg = Rig::defaults();
  EXPECT_TRUE(cfg.validate().isOk());
  cfg.unsatisfiable.window_steps = 0;
  EXPECT_FALSE(cfg.validate().isOk());
  cfg.unsatisfiable.window_steps = UnsatisfiableConfig::kMaxWindowSteps + 1;
  EXPECT_FALSE(cfg.validate().isOk());
  cfg = Rig::defaults();
  cfg.unsatisfiable.margin = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(cfg.validate().isOk());
  cfg = Rig::defaults();
  cfg.unsatisfiable.max_growth = 1.5;
  EXPECT_FALSE(cfg.validate().isOk());
}

}  // namespace
}  // namespace divnav::nav
