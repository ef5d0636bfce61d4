// The one episode scoring of both runners, fed by hand: outcomes from FOUND / terminated_not_found
// statuses and the ground truth, the per-target share of the mission's counters, the MultiON
// stop, a target whose end the scorer did not see, the episode cap.
#include "divnav/eval/episode_scorer.hpp"

#include <gtest/gtest.h>

#include "divnav/eval/episode_runner.hpp"

namespace divnav::eval {
namespace {

using dataflow::GroundTruthMsg;
using dataflow::MessagePool;
using dataflow::MessageRef;
using dataflow::MissionStatusMsg;
using nav::MissionState;
using nav::TerminationReason;

struct Fixture {
  Fixture() {
    auto g = generateEpisode(3);
    EXPECT_TRUE(g.hasValue());
    gen = std::move(*g);
    config.protocol = Protocol::kRealWorld;
  }
  /// Ground truth with the agent at (x, y) after `path_m` travelled, frame `seq`.
  MessageRef<GroundTruthMsg> at(double x, double y, double path_m, std::uint64_t seq) {
    auto* slot = gt_pool.acquire();
    slot->value.agent_x_m = x;
    slot->value.agent_y_m = y;
    slot->value.path_length_m = path_m;
    slot->value.header.seq = seq;
    return MessageRef<GroundTruthMsg>(slot);
  }
  /// The centre of target i's instance (within its footprint).
  std::pair<double, double> centreOf(int i) const {
    const auto* inst =
        gen.scene->findInstance(gen.episode.targets[static_cast<std::size_t>(i)].instance_id);
    EXPECT_NE(inst, nullptr);
    const auto c = inst->bounds.centre();
    return {c.x(), c.y()};
  }
  static MissionStatusMsg status(int target, std::uint64_t query, MissionState state,
                                 std::uint64_t step, std::uint64_t frame) {
    MissionStatusMsg s;
    s.target_index = target;
    s.target_count = 3;
    s.query_id = query;
    s.state = state;
    s.step = step;
    s.header.source_seq = frame;
    return s;
  }
  dataflow::QuerySetMsg querySet(std::uint64_t id, int target) const {
    dataflow::QuerySetMsg q;
    q.query_id = id;
    q.texts = {gen.episode.targets[static_cast<std::size_t>(target)].category, "table"};
    q.decomposition.primary = gen.episode.targets[static_cast<std::size_t>(target)].category;
    return q;
  }

  GeneratedEpisode gen;
  EpisodeRunConfig config;
  MessagePool<GroundTruthMsg> gt_pool{16};
};

TEST(EpisodeScorer, ScoresFoundWrongFoundAndGiveUpFromTheStatusesAndTheGroundTruth) {
  Fixture f;
  EpisodeTrace trace;
  std::vector<std::pair<int, std::uint64_t>> ended;
  EpisodeScorer scorer(*f.gen.scene, f.gen.episode, f.config, sim::AgentConfig{}, &trace,
                       [&](int i, std::uint64_t q, const TargetResult&) {
                         ended.push_back({i, q});
                       });
  const auto [x0, y0] = f.centreOf(0);
  // Target 0: starts 2 m of path in, 3 validations before it began, FOUND at its instance.
  scorer.onGroundTruth(f.at(x0 + 3.0, y0, 2.0, 1));
  scorer.onQuerySet(f.querySet(1, 0));
  auto s = Fixture::status(0, 1, MissionState::kWaiting, 0, 1);
  s.validations = 3;
  s.rejections = 1;
  scorer.onStatus(s);
  EXPECT_EQ(scorer.current(), 0);
  scorer.onGroundTruth(f.at(x0, y0, 7.5, 2));
  s = Fixture::status(0, 1, MissionState::kFound, 40, 2);
  s.validations = 5;
  s.rejections = 2;
  s.approach_timeouts = 1;
  s.checked_resets = 2;
  s.found = 1;
  scorer.onStatus(s);
  const TargetResult& t0 = scorer.result().targets[0];
  EXPECT_EQ(t0.outcome, TargetOutcome::kSuccess);
  EXPECT_EQ(t0.termination, "found");
  EXPECT_EQ(t0.steps, 40);
  EXPECT_DOUBLE_EQ(t0.path_length_m, 5.5);
  EXPECT_EQ(t0.validations, 2);
  EXPECT_EQ(t0.rejections, 1);
  EXPECT_EQ(t0.approach_timeouts, 1);
  EXPECT_EQ(t0.checked_resets, 2);
  EXPECT_EQ(t0.query_set.size(), 2u);
  EXPECT_TRUE(t0.primary_ok);
  EXPECT_GE(t0.shortest_m, 0.0);
  EXPECT_DOUBLE_EQ(t0.found_distance_m, 0.0);
  EXPECT_TRUE(trace.targets[0].found);
  EXPECT_EQ(trace.trajectory.size(), 2u);
  // A repeated FOUND status of an ended target changes nothing.
  s.step = 41;
  scorer.onStatus(s);
  EXPECT_EQ(scorer.result().targets[0].steps, 40);

  // Target 1: FOUND 20 m away from its instance: a false positive.
  const auto [x1, y1] = f.centreOf(1);
  scorer.onQuerySet(f.querySet(2, 1));
  scorer.onStatus(Fixture::status(1, 2, MissionState::kSearching, 1, 3));
  scorer.onGroundTruth(f.at(x1 + 20.0, y1, 9.0, 4));
  auto found = Fixture::status(1, 2, MissionState::kFound, 12, 4);
  found.found = 2;
  scorer.onStatus(found);
  EXPECT_EQ(scorer.result().targets[1].outcome, TargetOutcome::kFalsePositive);
  EXPECT_GT(scorer.result().targets[1].found_distance_m, 19.0);
  EXPECT_FALSE(scorer.stopped());  // real-world protocol: every target is attempted

  // Target 2: the budget runs out while searching; the reason is the TNF cause.
  scorer.onStatus(Fixture::status(2, 3, MissionState::kSearching, 1, 5));
  EXPECT_FALSE(scorer.allEnded());
  auto gave_up = Fixture::status(2, 3, MissionState::kTerminatedNotFound, 500, 6);
  gave_up.termination = TerminationReason::kStepBudget;
  scorer.onStatus(gave_up);
  EXPECT_EQ(scorer.result().targets[2].outcome, TargetOutcome::kNotFound);
  EXPECT_EQ(scorer.result().targets[2].termination, "step_budget");
  EXPECT_FALSE(scorer.result().targets[2].primary_ok);  // no query set of query 3 was seen
  EXPECT_TRUE(scorer.allEnded());
  EXPECT_EQ(scorer.endFrame(), 6u);
  EXPECT_EQ(ended, (std::vector<std::pair<int, std::uint64_t>>{{0, 1}, {1, 2}, {2, 3}}));
}

TEST(EpisodeScorer, MultiOnStopsAtTheFirstTargetThatIsNotASuccess) {
  Fixture f;
  f.config.protocol = Protocol::kMultiOn;
  EpisodeScorer scorer(*f.gen.scene, f.gen.episode, f.config, sim::AgentConfig{}, nullptr);
  const auto [x0, y0] = f.centreOf(0);
  scorer.onGroundTruth(f.at(x0 + 30.0, y0, 0.0, 1));
  scorer.onStatus(Fixture::status(0, 1, MissionState::kSearching, 1, 1));
  EXPECT_FALSE(scorer.stopped());
  scorer.onStatus(Fixture::status(0, 1, MissionState::kFound, 9, 2));
  EXPECT_TRUE(scorer.stopped());
  EXPECT_EQ(scorer.endFrame(), 2u);
  EXPECT_EQ(scorer.result().targets[1].outcome, TargetOutcome::kNotAttempted);
}

TEST(EpisodeScorer, AnUnseenEndIsTakenFromTheFoundCountAndTheCapEndsTheRunningTarget) {
  Fixture f;
  EpisodeScorer scorer(*f.gen.scene, f.gen.episode, f.config, sim::AgentConfig{}, nullptr);
  const auto [x0, y0] = f.centreOf(0);
  scorer.onGroundTruth(f.at(x0, y0, 0.0, 1));
  scorer.onStatus(Fixture::status(0, 1, MissionState::kApproaching, 30, 1));
  // Target 0's FOUND status was lost; target 1's first status counts one FOUND.
  auto next = Fixture::status(1, 2, MissionState::kWaiting, 0, 2);
  next.found = 1;
  scorer.onStatus(next);
  EXPECT_EQ(scorer.result().targets[0].outcome, TargetOutcome::kSuccess);
  EXPECT_EQ(scorer.result().targets[0].steps, 30);
  // Target 1's end lost too, and no FOUND counted: not found.
  auto third = Fixture::status(2, 3, MissionState::kSearching, 2, 3);
  third.found = 1;
  scorer.onStatus(third);
  EXPECT_EQ(scorer.result().targets[1].outcome, TargetOutcome::kNotFound);
  EXPECT_EQ(scorer.result().targets[1].termination, "terminated_not_found");
  // The run stops with target 2 running.
  scorer.endRunning("episode_cap", 77);
  EXPECT_EQ(scorer.result().targets[2].outcome, TargetOutcome::kNotFound);
  EXPECT_EQ(scorer.result().targets[2].termination, "episode_cap");
  EXPECT_EQ(scorer.result().targets[2].steps, 77);
  EXPECT_TRUE(scorer.allEnded());
  EXPECT_EQ(scorer.endFrame(), 0u);  // no status ended the episode
}

// Issue 17: an unsatisfiable target succeeds only by the "constraint not satisfied" ending; any
// FOUND is wrong, even at its decoy; a satisfiable target that ends so is a not-found.
TEST(EpisodeScorer, UnsatisfiableTargetsAreRightOnlyWhenTheMissionSaysSo) {
  Fixture f;
  f.gen.episode.targets[0].satisfiable = false;
  f.gen.episode.targets[1].satisfiable = false;
  EpisodeScorer scorer(*f.gen.scene, f.gen.episode, f.config, sim::AgentConfig{}, nullptr, {});
  const auto [x0, y0] = f.centreOf(0);
  scorer.onGroundTruth(f.at(x0, y0, 0.0, 1));
  scorer.onQuerySet(f.querySet(1, 0));
  scorer.onStatus(Fixture::status(0, 1, MissionState::kSearching, 1, 1));
  auto no = Fixture::status(0, 1, MissionState::kTerminatedNotFound, 220, 2);
  no.termination = TerminationReason::kConstraintNotSatisfied;
  no.termination_detail = "not_found: constraint not satisfied: 'cup' peaks at 0.80";
  scorer.onStatus(no);
  EXPECT_EQ(scorer.result().targets[0].outcome, TargetOutcome::kSuccess);
  EXPECT_EQ(scorer.result().targets[0].termination, "constraint_not_satisfied");
  EXPECT_EQ(scorer.result().targets[0].termination_detail, no.termination_detail);
  EXPECT_FALSE(scorer.result().targets[0].satisfiable);

  // FOUND at the unsatisfiable target's own instance (its decoy): a false positive.
  const auto [x1, y1] = f.centreOf(1);
  scorer.onQuerySet(f.querySet(2, 1));
  scorer.onStatus(Fixture::status(1, 2, MissionState::kSearching, 1, 3));
  scorer.onGroundTruth(f.at(x1, y1, 1.0, 4));
  auto found = Fixture::status(1, 2, MissionState::kFound, 30, 4);
  found.found = 1;
  scorer.onStatus(found);
  EXPECT_EQ(scorer.result().targets[1].outcome, TargetOutcome::kFalsePositive);

  // A satisfiable target declared unsatisfiable: not found (a wrong "no").
  scorer.onStatus(Fixture::status(2, 3, MissionState::kSearching, 1, 5));
  auto wrong = Fixture::status(2, 3, MissionState::kTerminatedNotFound, 300, 6);
  wrong.termination = TerminationReason::kConstraintNotSatisfied;
  scorer.onStatus(wrong);
  EXPECT_EQ(scorer.result().targets[2].outcome, TargetOutcome::kNotFound);
  EXPECT_EQ(scorer.result().targets[2].termination, "constraint_not_satisfied");
}

}  // namespace
}  // namespace divnav::eval
