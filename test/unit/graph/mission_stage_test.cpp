// MissionStage with hand-fed topics: instruction sequence, searching toward the select stage's
// goal, consensus-gated approach, facing + validation request, FOUND on confirmation, rejection
// (and candidates near a rejected place ignored), the OneMap baseline (primary-only query scope,
// no validation), step budget under both protocols, bad input rejected and counted.
#include <gtest/gtest.h>

#include <cmath>

#include "divnav/dataflow/topics.hpp"
#include "divnav/graph/mission_stage.hpp"
#include "divnav/graph/stage_registry.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

BeliefMapConfig tinyMap() {
  BeliefMapConfig c;
  c.grid.size_x = 64;
  c.grid.size_y = 64;
  c.grid.cell_size_m = 0.1;
  return c;
}

class MissionFixture {
 public:
  explicit MissionFixture(MissionStageConfig cfg)
      : cfg_from_topic(cfg.instructions_from_topic), stage("mission", withMap(std::move(cfg))) {
    q_pub = *bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "test");
    c_pub =
        *bus.advertise<CandidatesMsg>(topics::kCandidates.name, topics::kCandidates.kind, "test");
    l_pub = *bus.advertise<LayersMsg>(topics::kLayers.name, topics::kLayers.kind, "test");
    w_pub = *bus.advertise<MapWindowMsg>(topics::kCombined.name, topics::kCombined.kind, "test");
    d_pub =
        *bus.advertise<DetectionsMsg>(topics::kDetections.name, topics::kDetections.kind, "test");
    o_pub = *bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                           "test");
    v_pub = *bus.advertise<ValidationResultMsg>(topics::kValidationResult.name,
                                                topics::kValidationResult.kind, "test");
    if (cfg_from_topic) {
      i_pub = *bus.advertise<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                             "operator");
    }
    EXPECT_TRUE(stage.connect(bus).isOk());
    instr = *bus.subscribe<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                           Delivery::kQueue);
    action =
        *bus.subscribe<ActionMsg>(topics::kAction.name, topics::kAction.kind, Delivery::kQueue);
    request = *bus.subscribe<ValidationRequestMsg>(
        topics::kValidationRequest.name, topics::kValidationRequest.kind, Delivery::kQueue);
    status = *bus.subscribe<MissionStatusMsg>(topics::kMissionStatus.name,
                                              topics::kMissionStatus.kind, Delivery::kQueue);
    path = *bus.subscribe<PathMsg>(topics::kPath.name, topics::kPath.kind, Delivery::kLatest);
    bus.freeze();
    EXPECT_TRUE(stage.start().isOk());
  }

  static MissionStageConfig withMap(MissionStageConfig c) {
    c.map = tinyMap();
    return c;
  }

  void publishQuery(std::uint64_t id, std::vector<std::string> texts) {
    auto m = q_pub.loan();
    if (!m) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    m->query_id = id;
    m->texts = texts;
    m->embedding_dim = 4;
    m->embeddings.assign(texts.size() * 4, 0.0f);
    for (std::size_t i = 0; i < texts.size(); ++i) m->embeddings[i * 4 + (i % 4)] = 1.0f;
    if (!texts.empty()) m->decomposition.primary = texts.front();
    m->decomposition.query_set = texts;
    q_pub.publish(std::move(m));
  }
  void publishMap(std::uint64_t query_id, double peak_x, double peak_y) {
    const GridGeometry g = tinyMap().grid;
    const auto n = static_cast<std::size_t>(g.cellCount());
    auto l = l_pub.loan();
    if (!l) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    l->cell_size_m = g.cell_size_m;
    l->query_id = query_id;
    l->layers.size_x = g.size_x;
    l->layers.size_y = g.size_y;
    l->layers.observed.assign(n, 1);
    l->layers.explored.assign(n, 1);
    l->layers.checked.assign(n, 0);
    l->layers.occupied.assign(n, 0);
    l->layers.navigable.assign(n, 1);
    l_pub.publish(std::move(l));
    auto w = w_pub.loan();
    if (!w) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    w->query_id = query_id;
    w->grid_size_x = g.size_x;
    w->grid_size_y = g.size_y;
    w->window = {0, 0, g.size_x, g.size_y};
    w->layers = 1;
    w->full = true;
    w->values.assign(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {  // a gentle gradient, so the top 5 % is small
      w->values[i] = 0.05f + 0.1f * static_cast<float>(i % g.size_x) / g.size_x;
    }
    const auto c = *g.cellAt(peak_x, peak_y);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        w->values[static_cast<std::size_t>(g.linear({c.ix + dx, c.iy + dy}))] = 1.0f;
      }
    }
    w_pub.publish(std::move(w));
  }
  void publishCandidates(std::uint64_t query_id, std::vector<nav::NavCandidate> items, int chosen) {
    auto m = c_pub.loan();
    if (!m) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    m->query_id = query_id;
    m->items = std::move(items);
    m->chosen_index = chosen;
    c_pub.publish(std::move(m));
  }
  void publishDetection(std::uint64_t query_id, std::uint64_t source_seq, double x, double y,
                        float score) {
    auto m = d_pub.loan();
    if (!m) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    m->header.source_seq = source_seq;
    m->query_id = query_id;
    DetectionItem it;
    it.detection.label = "cup";
    it.detection.score = score;
    it.detection.box = {10, 10, 20, 20};
    it.has_position = true;
    it.position_W[0] = x;
    it.position_W[1] = y;
    it.position_W[2] = 0.8;
    m->items = {it};
    d_pub.publish(std::move(m));
  }
  void publishVerdict(std::uint64_t request_id, std::uint64_t query_id, bool confirmed) {
    auto m = v_pub.loan();
    if (!m) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    m->request_id = request_id;
    m->query_id = query_id;
    m->ok = true;
    m->primary_present = true;
    m->constraint_holds = confirmed;
    v_pub.publish(std::move(m));
  }
  /// An observation at (x, y, yaw) and one tick. Returns its source_seq.
  std::uint64_t observe(double x, double y, double yaw) {
    auto m = o_pub.loan();
    if (!m) {
      ADD_FAILURE() << "pool exhausted";
      return 0;
    }
    m->header.source_seq = ++seq;
    m->width_px = 64;
    m->height_px = 64;
    m->intrinsics = CameraIntrinsics::fromHorizontalFov(64, 64, 79.0);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    // Camera: x right, y down, z forward (optical axis along the yaw).
    T.block<3, 1>(0, 0) = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0.0);
    T.block<3, 1>(0, 1) = Eigen::Vector3d(0.0, 0.0, -1.0);
    T.block<3, 1>(0, 2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    T.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, 0.88);
    m->T_W_C = T;
    o_pub.publish(std::move(m));
    stage.tick(TickContext{});
    return seq;
  }
  std::string lastState() {
    std::string s;
    while (auto m = status.take()) {
      s = nav::missionStateName(m->state);
      last_found = m->found;
      last_finished = m->finished;
      last_termination = nav::terminationReasonName(m->termination);
      last_detail = m->termination_detail;
    }
    return s;
  }
  std::vector<ActionKind> actions() {
    std::vector<ActionKind> out;
    while (auto a = action.take()) {
      out.push_back(a->kind);
      last_search_epoch = a->header.search_epoch;
    }
    return out;
  }
  std::vector<std::pair<std::uint64_t, std::string>> instructions() {
    std::vector<std::pair<std::uint64_t, std::string>> out;
    while (auto m = instr.take()) {
      out.emplace_back(m->query_id, m->text);
      last_scope = m->scope;
      last_apply_relations = m->apply_relations;
    }
    return out;
  }

  /// An operator's instruction on the topic (instructions_from_topic).
  void publishInstruction(std::uint64_t id, const std::string& text) {
    auto m = i_pub.loan();
    ASSERT_TRUE(m);
    m->query_id = id;
    m->text = text;
    i_pub.publish(std::move(m));
  }

  bool cfg_from_topic = false;
  Bus bus;
  MissionStage stage;
  Publisher<InstructionMsg> i_pub;
  Publisher<QuerySetMsg> q_pub;
  Publisher<CandidatesMsg> c_pub;
  Publisher<LayersMsg> l_pub;
  Publisher<MapWindowMsg> w_pub;
  Publisher<DetectionsMsg> d_pub;
  Publisher<ObservationMsg> o_pub;
  Publisher<ValidationResultMsg> v_pub;
  Subscription<InstructionMsg> instr;
  Subscription<ActionMsg> action;
  Subscription<ValidationRequestMsg> request;
  Subscription<MissionStatusMsg> status;
  Subscription<PathMsg> path;
  std::uint64_t seq = 0;
  int last_found = 0;
  bool last_finished = false;
  std::string last_termination;
  std::uint32_t last_search_epoch = 0;
  QueryScope last_scope = QueryScope::kAll;
  bool last_apply_relations = false;
  std::string last_detail;
};

nav::NavCandidate candidate(double x, double y, float score,
                            nav::CandidateSource src = nav::CandidateSource::kFrontier) {
  nav::NavCandidate c;
  c.source = src;
  c.x_m = x;
  c.y_m = y;
  c.cell = *tinyMap().grid.cellAt(x, y);
  c.score = score;
  c.size_cells = 4;
  return c;
}

MissionStageConfig twoTargets(MissionMethod method = MissionMethod::kDivNav) {
  MissionStageConfig c;
  c.instructions = {"find the cup on the table", "find the towel"};
  c.method = method;
  return c;
}

// Up to the detection: query 1 answered, map and candidates in, searching toward the frontier.
void searchUntilDetection(MissionFixture& f) {
  auto ins = f.instructions();
  ASSERT_EQ(ins.size(), 1u);
  EXPECT_EQ(ins[0].first, 1u);
  EXPECT_EQ(ins[0].second, "find the cup on the table");
  f.observe(0, 0, 0);  // no query set yet: wait
  EXPECT_EQ(f.lastState(), "waiting");
  EXPECT_EQ(f.actions(), std::vector<ActionKind>{ActionKind::kStop});

  f.publishQuery(1, {"cup", "table"});
  f.publishMap(1, 1.0, 0.0);
  f.publishCandidates(1, {candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "searching");
  auto a = f.actions();
  ASSERT_EQ(a.size(), 1u);
  EXPECT_NE(a[0], ActionKind::kMoveForward);  // the goal is behind: turn first
  auto p = f.path.take();
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->has_goal);
  EXPECT_FALSE(p->goal_is_object);
  EXPECT_NEAR(p->goal.x_m, -2.0, 1e-9);
  EXPECT_FALSE(p->waypoints.empty());

  // A detection of the primary target in the top 5 % of S_comb: approach it.
  const auto s = f.seq + 1;
  f.publishDetection(1, s, 1.0, 0.0, 0.9);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "approaching");
  EXPECT_EQ(f.actions(), std::vector<ActionKind>{ActionKind::kMoveForward});
}

TEST(MissionStage, FindsConfirmsAndMovesToTheNextInstruction) {
  MissionFixture f(twoTargets());
  searchUntilDetection(f);
  // Within 0.5 m and facing the object: validating, the request goes out with this frame.
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "validating");
  auto r = f.request.take();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->request_id, 1u);
  EXPECT_EQ(r->query_id, 1u);
  EXPECT_EQ(r->instruction, "find the cup on the table");
  EXPECT_EQ(r->decomposition.primary, "cup");
  EXPECT_GT(r->box.x_max_px, r->box.x_min_px);
  EXPECT_NEAR(r->candidate_W[0], 1.0, 1e-9);
  EXPECT_EQ(f.stage.validationsSent(), 1u);
  EXPECT_TRUE(f.instructions().empty());

  f.publishVerdict(7, 1, true);  // stale request id: ignored
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "validating");
  f.publishVerdict(1, 1, true);
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "found");
  EXPECT_EQ(f.last_found, 1);
  // The next observation starts target 2 with a new query id.
  f.observe(0.6, 0.0, 0.0);
  auto ins = f.instructions();
  ASSERT_EQ(ins.size(), 1u);
  EXPECT_EQ(ins[0].first, 2u);
  EXPECT_EQ(ins[0].second, "find the towel");
  EXPECT_EQ(f.stage.targetIndex(), 1);
  EXPECT_EQ(f.lastState(), "waiting");
}

TEST(MissionStage, FacesTheObjectBeforeAskingForValidation) {
  MissionFixture f(twoTargets());
  searchUntilDetection(f);
  // Arrived but looking away (+90 deg): turn right until facing, then request.
  f.observe(0.6, 0.0, M_PI / 2);
  EXPECT_EQ(f.lastState(), "validating");
  EXPECT_FALSE(f.request.take());
  EXPECT_EQ(f.actions().back(), ActionKind::kTurnRight);
  f.observe(0.6, 0.0, 0.1);
  EXPECT_TRUE(f.request.take());
}

TEST(MissionStage, RejectionBlacklistsThePlace) {
  MissionFixture f(twoTargets());
  searchUntilDetection(f);
  f.observe(0.6, 0.0, 0.0);
  ASSERT_TRUE(f.request.take());
  f.publishVerdict(1, 1, false);
  // The select stage now proposes a cluster at the rejected object (higher score) and the frontier.
  f.publishCandidates(
      1, {candidate(1.0, 0.0, 2.0, nav::CandidateSource::kCluster), candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "searching");
  EXPECT_EQ(f.stage.rejections(), 1u);
  auto p = f.path.take();
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->goal.x_m, -2.0, 1e-9);  // the rejected cluster is ignored
  // The same object detected again is not approached a second time.
  f.publishDetection(1, f.seq + 1, 1.0, 0.05, 0.95);
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "searching");
}

TEST(MissionStage, OneMapBaselineQueriesThePrimaryOnlyAndSkipsValidation) {
  MissionFixture f(twoTargets(MissionMethod::kOneMap));
  auto ins = f.instructions();
  ASSERT_EQ(ins.size(), 1u);  // one instruction, decomposed once, with the primary-only scope
  EXPECT_EQ(ins[0].first, 1u);
  EXPECT_EQ(ins[0].second, "find the cup on the table");
  EXPECT_EQ(f.last_scope, QueryScope::kPrimary);
  f.publishQuery(1, {"cup"});
  f.publishMap(1, 1.0, 0.0);
  f.publishCandidates(1, {candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "searching");
  EXPECT_TRUE(f.instructions().empty());  // no second instruction
  f.publishDetection(1, f.seq + 1, 1.0, 0.0, 0.9);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "approaching");
  f.observe(0.6, 0.0, 0.0);
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "found");
  EXPECT_FALSE(f.request.take());  // no validation
  EXPECT_EQ(f.stage.validationsSent(), 0u);
}

TEST(MissionStage, DivNavAblationsSetTheScopeAndSkipValidation) {
  MissionStageConfig c = twoTargets();
  c.query_scope = QueryScope::kStated;
  c.validation = false;
  MissionFixture f(c);
  (void)f.instructions();
  EXPECT_EQ(f.last_scope, QueryScope::kStated);
  f.publishQuery(1, {"cup", "table"});
  f.publishMap(1, 1.0, 0.0);
  f.publishCandidates(1, {candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0, 0, 0);
  f.publishDetection(1, f.seq + 1, 1.0, 0.0, 0.9);
  f.observe(0, 0, 0);
  f.observe(0.6, 0.0, 0.0);
  f.observe(0.6, 0.0, 0.0);
  EXPECT_EQ(f.lastState(), "found");
  EXPECT_EQ(f.stage.validationsSent(), 0u);
  MissionFixture full(twoTargets());
  (void)full.instructions();
  EXPECT_EQ(full.last_scope, QueryScope::kAll);
}

// As OneMap: forward actions that do not move the agent (something the map does not show is in
// the way) make the cell ahead an obstacle after more than 5 steps, and the path goes around it.
TEST(MissionStage, StuckInFrontOfAnUnmappedObstaclePlansAroundIt) {
  MissionFixture f(twoTargets());
  f.publishQuery(1, {"cup", "table"});
  f.publishMap(1, 1.0, 0.0);
  f.publishCandidates(1, {candidate(2.0, 0.0, 1.2)}, 0);
  auto through = [](const PathMsg& p) {
    for (const auto& w : p.waypoints) {
      if (w.x_m > 0.1 && w.x_m < 0.4 && w.y_m > -0.1 && w.y_m < 0.2) return true;
    }
    return false;
  };
  f.observe(0, 0, 0);
  auto p = f.path.take();
  ASSERT_TRUE(p);
  EXPECT_TRUE(through(*p));  // straight ahead at first
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(f.actions(), std::vector<ActionKind>{ActionKind::kMoveForward}) << i;
    f.observe(0, 0, 0);  // did not move
  }
  p = f.path.take();
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->waypoints.empty());
  EXPECT_FALSE(through(*p));  // around the cell that blocked the agent
  EXPECT_NEAR(p->goal.x_m, 2.0, 1e-9);
}

TEST(MissionStage, LowDetectorScoreOrLowSCombDoesNotPass) {
  MissionFixture f(twoTargets());
  f.publishQuery(1, {"cup", "table"});
  f.publishMap(1, 1.0, 0.0);
  f.publishCandidates(1, {candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0, 0, 0);
  f.publishDetection(1, f.seq + 1, 1.0, 0.0, 0.3);  // detector score below 0.5
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "searching");
  f.publishDetection(1, f.seq + 1, -1.5, 1.5, 0.9);  // S_comb ~0.08: not in the top 5 %
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "searching");
  f.publishDetection(1, f.seq, 1.0, 0.0, 0.9);  // an older frame's detection: ignored
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "searching");
}

TEST(MissionStage, StepBudgetUnderBothProtocols) {
  for (bool continue_after : {false, true}) {
    MissionStageConfig c = twoTargets();
    c.mission.step_budget = 3;
    c.mission.continue_after_not_found = continue_after;
    MissionFixture f(c);
    f.publishQuery(1, {"cup", "table"});
    f.publishMap(1, 1.0, 0.0);
    f.publishCandidates(1, {candidate(-2.0, 0.0, 1.2)}, 0);
    (void)f.instructions();
    for (int i = 0; i < 3; ++i) f.observe(0, 0, 0);
    EXPECT_EQ(f.lastState(), "terminated_not_found");
    f.observe(0, 0, 0);
    if (continue_after) {
      EXPECT_EQ(f.instructions().size(), 1u);  // real-world protocol: the next target
      EXPECT_FALSE(f.stage.finished());
    } else {
      EXPECT_TRUE(f.instructions().empty());  // MultiON: the episode ends
      EXPECT_TRUE(f.stage.finished());
      EXPECT_EQ(f.lastState(), "complete");
      EXPECT_TRUE(f.last_finished);
    }
  }
}

// Issue 10, defect 4: no candidate left is not a give-up. The mission asks the map owner to reset
// C (the count in its status grows) and searches on; a visited search goal is open again.
TEST(MissionStage, NoCandidatesResetsTheSearchedMapAndSearchesOn) {
  MissionStageConfig c = twoTargets();
  c.mission.step_budget = 12;
  MissionFixture f(c);
  f.publishQuery(1, {"cup", "table"});
  f.publishMap(1, 1.0, 0.0);
  f.publishCandidates(1, {}, -1);
  std::uint32_t resets = 0;
  std::string state;
  for (int i = 0; i < 11; ++i) {
    f.observe(0, 0, 0);
    while (auto m = f.status.take()) {
      resets = m->checked_resets;
      state = nav::missionStateName(m->state);
      EXPECT_EQ(m->termination, nav::TerminationReason::kNone);
    }
    EXPECT_EQ(state, "searching") << i;
    (void)f.actions();
    // The request rides on the actions (and from there on the frames): the same count.
    EXPECT_EQ(f.last_search_epoch, resets) << i;
  }
  EXPECT_EQ(resets, 3u);  // after 3, 6 and 9 steps without a candidate
  EXPECT_EQ(f.stage.machine().checkedResets(), 3);
  f.observe(0, 0, 0);  // the budget
  EXPECT_EQ(f.lastState(), "terminated_not_found");
  EXPECT_EQ(f.stage.machine().termination(), nav::TerminationReason::kNoCandidates);
  EXPECT_EQ(f.last_termination, "no_candidates");  // the status says why
}

TEST(MissionStage, BadInputIsRejectedAndCounted) {
  MissionFixture f(twoTargets());
  f.publishQuery(1, {});  // no texts
  {
    auto w = f.w_pub.loan();  // another grid
    if (!w) {
      ADD_FAILURE() << "pool exhausted";
      return;
    }
    w->query_id = 1;
    w->grid_size_x = 8;
    w->grid_size_y = 8;
    w->window = {0, 0, 8, 8};
    w->full = true;
    w->values.assign(64, 0.f);
    f.w_pub.publish(std::move(w));
  }
  f.observe(0, 0, 0);
  EXPECT_GE(f.stage.health().snapshot().rejected, 2u);
  EXPECT_EQ(f.lastState(), "waiting");
  // A broken pose is rejected without an action.
  auto m = f.o_pub.loan();
  if (!m) {
    ADD_FAILURE() << "pool exhausted";
    return;
  }
  m->T_W_C(0, 0) = std::nan("");
  f.o_pub.publish(std::move(m));
  (void)f.actions();
  f.stage.tick(TickContext{});
  EXPECT_TRUE(f.actions().empty());
  EXPECT_GE(f.stage.health().snapshot().rejected, 3u);
}

// A robot's operator: instructions come in on the topic (ros2_instructions), each one target
// under its own query id; the robot stands still before the first and after one ends; a newer
// instruction supersedes the current one at once.
TEST(MissionStage, InstructionsFromTheTopicDriveTheTargets) {
  MissionStageConfig c;
  c.instructions_from_topic = true;
  c.mission.step_budget = 2;
  c.mission.continue_after_not_found = true;
  MissionFixture f(c);
  f.observe(0, 0, 0);  // nothing to do yet
  EXPECT_EQ(f.lastState(), "waiting");
  EXPECT_EQ(f.actions(), std::vector<ActionKind>{ActionKind::kStop});

  f.publishInstruction(5, "find the cup on the table");
  (void)f.instructions();  // the operator's own message on the bus, not the mission's
  f.publishQuery(5, {"cup", "table"});
  f.publishMap(5, 1.0, 0.0);
  f.publishCandidates(5, {candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "searching");
  EXPECT_EQ(f.stage.queryId(), 5u);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "terminated_not_found");  // the step budget of 2
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "complete");  // one target per instruction: then stand still
  EXPECT_EQ(f.actions().back(), ActionKind::kStop);

  // An instruction whose id is not newer is refused; a newer one starts a target.
  f.publishInstruction(5, "find the towel");
  f.observe(0, 0, 0);
  EXPECT_EQ(f.stage.queryId(), 5u);
  EXPECT_GE(f.stage.health().snapshot().rejected, 1u);
  f.publishInstruction(6, "find the towel");
  f.publishQuery(6, {"towel"});
  f.publishMap(6, 1.0, 0.0);
  f.publishCandidates(6, {candidate(-2.0, 0.0, 1.2)}, 0);
  f.observe(0, 0, 0);
  EXPECT_EQ(f.stage.queryId(), 6u);
  EXPECT_EQ(f.lastState(), "searching");
  // Superseded while searching: the newer instruction is the target at once.
  f.publishInstruction(9, "find the lamp");
  f.observe(0, 0, 0);
  EXPECT_EQ(f.stage.queryId(), 9u);
  EXPECT_EQ(f.lastState(), "waiting");  // for query 9's decomposition
  // On the topic only the operator's instructions: the mission sends none of its own.
  std::vector<std::uint64_t> ids;
  for (const auto& [id, text] : f.instructions()) ids.push_back(id);
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{5, 6, 9}));
}

TEST(MissionStage, InstructionsFromTheTopicAreDivNavsAndComeWithoutAList) {
  MissionStageConfig c;
  c.instructions_from_topic = true;
  EXPECT_TRUE(c.validate());
  c.instructions = {"find the cup"};
  EXPECT_FALSE(c.validate());
  c.instructions.clear();
  c.method = MissionMethod::kOneMap;
  EXPECT_FALSE(c.validate());
  StageRegistry registry;
  ASSERT_TRUE(registerMissionStage(registry));
  EXPECT_TRUE(registry.create("mission", YAML::Load("{instructions_from: topic}")));
  auto bad = registry.create("mission", YAML::Load("{instructions_from: radio}"));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.status().message().find("instructions_from"), std::string::npos);
}

TEST(MissionStage, InvalidConfigFailsToConnect) {
  Bus bus;
  MissionStageConfig c;  // no instructions
  MissionStage s("mission", c);
  EXPECT_FALSE(s.connect(bus).isOk());
}

TEST(MissionStage, RegistryCreatesItFromYaml) {
  StageRegistry r;
  ASSERT_TRUE(registerMissionStage(r).isOk());
  auto s = r.create("mission", YAML::Load("{instructions: 'find the cup|find the towel', method: "
                                          "onemap, step_budget: 100, map: {size_x: 64, size_y: "
                                          "64}}"));
  ASSERT_TRUE(s.hasValue()) << s.status().toString();
  EXPECT_EQ((*s)->name(), "mission");
  EXPECT_FALSE(r.create("mission", YAML::Load("{instructions: 'x', bogus: 1}")).hasValue());
  EXPECT_FALSE(r.create("mission", YAML::Load("{method: divnav}")).hasValue());  // none
  EXPECT_FALSE(r.create("mission", YAML::Load("{instructions: 'x', method: other}")).hasValue());
}

// Issue 17: DIV-Nav asks for the relations as operators, DIV-Nav as published and OneMap do not.
TEST(MissionStage, OnlyDivNavAsksForTheRelationOperators) {
  for (const auto& [method, apply] :
       {std::pair{MissionMethod::kDivNav, true}, std::pair{MissionMethod::kDivNavPaper, false},
        std::pair{MissionMethod::kOneMap, false}}) {
    MissionFixture f(twoTargets(method));
    ASSERT_EQ(f.instructions().size(), 1u);
    EXPECT_EQ(f.last_apply_relations, apply) << missionMethodName(method);
    EXPECT_EQ(missionMethodFromName(missionMethodName(method)), method);
  }
}

// A decomposition that is not understood ends the target at once, with the reason in the status;
// the next target starts.
TEST(MissionStage, ANotUnderstoodInstructionIsReportedAndTheNextTargetStarts) {
  MissionStageConfig c = twoTargets();
  c.mission.continue_after_not_found = true;
  MissionFixture f(c);
  ASSERT_EQ(f.instructions().size(), 1u);
  {
    auto m = f.q_pub.loan();
    ASSERT_TRUE(m);
    m->query_id = 1;
    m->decomposition.instruction = "find the cup on the table";
    m->decomposition.understood = false;
    m->decomposition.not_understood_reason = "no object named";
    f.q_pub.publish(std::move(m));
  }
  f.observe(0, 0, 0);
  EXPECT_EQ(f.lastState(), "terminated_not_found");
  EXPECT_EQ(f.last_termination, "not_understood");
  EXPECT_NE(f.last_detail.find("not understood: no object named"), std::string::npos)
      << f.last_detail;
  f.observe(0, 0, 0);
  EXPECT_EQ(f.instructions().size(), 1u);  // the second target
  EXPECT_EQ(f.stage.health().snapshot().rejected, 0u);
}

}  // namespace
}  // namespace divnav::graph
