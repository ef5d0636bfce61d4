// The decompose stage in lockstep: instruction -> query set (same query_id, unit embeddings, full
// decomposition); the asynchronous worker path gives the same query set as the synchronous one;
// bad instructions are rejected and counted; the LVLM backend falls back to the rules when the
// server is unreachable.
#include "divnav/graph/decompose_stage.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "io_stage_fixtures.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

struct DecomposeRig {
  explicit DecomposeRig(const DecomposeStageConfig& config) : exec(clock, 100'000'000) {
    auto s = makeSimDecomposeStage("decompose", config, testing::makeTwoRemotesRoom(),
                                   sim::SimEncoderConfig{});
    EXPECT_TRUE(s.hasValue()) << s.status().toString();
    stage = std::move(*s);
    EXPECT_TRUE(stage->connect(bus).isOk());
    in = *bus.advertise<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                        "test");
    out = *bus.subscribe<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind,
                                      Delivery::kQueue);
    bus.freeze();
    exec.add(*stage);
    EXPECT_TRUE(exec.start().isOk());
  }
  ~DecomposeRig() { exec.stop(); }
  void send(std::uint64_t id, const std::string& text, QueryScope scope = QueryScope::kAll,
            bool apply_relations = true) {
    Loan<InstructionMsg> m = in.loan();
    ASSERT_TRUE(m);
    m->query_id = id;
    m->text = text;
    m->scope = scope;
    m->apply_relations = apply_relations;
    in.publish(std::move(m));
  }
  /// Synchronous stage: sends one instruction and returns its query set of the same tick.
  MessageRef<QuerySetMsg> decomposeNow(std::uint64_t id, const std::string& text,
                                       bool apply_relations = true) {
    send(id, text, QueryScope::kAll, apply_relations);
    exec.step();
    return out.take();
  }
  /// Steps until a query set comes out (asynchronous: the worker needs real time; bounded).
  MessageRef<QuerySetMsg> next() {
    for (int i = 0; i < 20000; ++i) {
      exec.step();
      if (auto q = out.take()) return q;
      if (stage->synchronous()) return {};
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return {};
  }
  runtime::SimulatedClock clock;
  Bus bus;
  std::unique_ptr<DecomposeStage> stage;
  LockstepExecutor exec;
  Publisher<InstructionMsg> in;
  Subscription<QuerySetMsg> out;
};

DecomposeStageConfig sync() {
  DecomposeStageConfig c;
  c.synchronous = true;
  return c;
}

TEST(DecomposeStage, SynchronousGivesTheQuerySetInTheSameTick) {
  DecomposeRig rig(sync());
  rig.send(1, "find the remote on the table");
  rig.exec.step();
  auto q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->query_id, 1u);
  EXPECT_TRUE(q->validate().isOk()) << q->validate().toString();
  ASSERT_GE(q->texts.size(), 2u);
  EXPECT_EQ(q->texts[0], "remote");
  EXPECT_EQ(q->texts[1], "table");
  EXPECT_EQ(q->embedding_dim, 768);
  EXPECT_EQ(q->decomposition.primary, "remote");
  EXPECT_EQ(q->decomposition.source, "rules");
  EXPECT_EQ(q->instruction, "find the remote on the table");
  // Embeddings are the text encoder's, row by row.
  auto enc = sim::SimVisionLanguageEncoder::create(*testing::makeTwoRemotesRoom(), {});
  ASSERT_TRUE(enc.hasValue());
  std::vector<float> e(768);
  ASSERT_TRUE(enc->encode(std::string_view("table"), std::span<float>(e)).isOk());
  for (int k = 0; k < 768; ++k) EXPECT_EQ(q->embeddings[768 + k], e[k]);
  EXPECT_EQ(rig.stage->latency().count, 1u);
}

// The OneMap baseline's scope: the same decomposition, Q = {primary} (issue 10, defect 2: it used
// to re-send the primary's text, which the rules decomposed again into {cup, kitchen}).
TEST(DecomposeStage, QueryScopeRestrictsQ) {
  DecomposeRig rig(sync());
  rig.send(1, "find the cup", QueryScope::kPrimary);
  rig.exec.step();
  auto q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->texts, std::vector<std::string>{"cup"});
  EXPECT_EQ(q->embeddings.size(), static_cast<std::size_t>(q->embedding_dim));
  EXPECT_EQ(q->decomposition.query_set, std::vector<std::string>{"cup"});
  EXPECT_EQ(q->decomposition.targets.size(), 2u);  // cup and the inferred kitchen, for the record
  rig.send(2, "find the remote on the table", QueryScope::kStated);
  rig.exec.step();
  q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->texts, (std::vector<std::string>{"remote", "table"}));
  rig.send(3, "find the cup", QueryScope::kStated);
  rig.exec.step();
  q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->texts, std::vector<std::string>{"cup"});
  rig.send(4, "find the cup");
  rig.exec.step();
  q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->texts, (std::vector<std::string>{"cup", "kitchen"}));
}

TEST(DecomposeStage, AsynchronousPathGivesTheSameQuerySetAsSynchronous) {
  const std::vector<std::string> instructions = {
      "find the remote on the table", "I need to dry my hands", "the chair not in the kitchen",
      "find the blue rug", "the towel in the bathroom"};
  DecomposeRig s(sync());
  DecomposeRig a(DecomposeStageConfig{});
  ASSERT_FALSE(a.stage->synchronous());
  std::uint64_t id = 0;
  for (const std::string& text : instructions) {
    ++id;
    s.send(id, text);
    a.send(id, text);
    auto qs = s.next();
    auto qa = a.next();
    ASSERT_TRUE(qs) << text;
    ASSERT_TRUE(qa) << text;
    EXPECT_EQ(qa->query_id, id);
    EXPECT_EQ(qa->texts, qs->texts) << text;
    EXPECT_EQ(qa->embeddings, qs->embeddings) << text;
    EXPECT_EQ(qa->embedding_dim, qs->embedding_dim);
    EXPECT_EQ(qa->instruction, qs->instruction);
    EXPECT_EQ(qa->decomposition.primary, qs->decomposition.primary);
    EXPECT_EQ(qa->decomposition.query_set, qs->decomposition.query_set);
    ASSERT_EQ(qa->decomposition.targets.size(), qs->decomposition.targets.size());
    ASSERT_EQ(qa->decomposition.dropped.size(), qs->decomposition.dropped.size());
  }
  EXPECT_EQ(a.stage->latency().count, instructions.size());
  EXPECT_EQ(a.stage->published(), instructions.size());
  EXPECT_EQ(a.stage->health().snapshot().rejected, 0u);
}

TEST(DecomposeStage, AsynchronousDropsAResultOvertakenByANewerInstruction) {
  DecomposeRig a(DecomposeStageConfig{});
  a.send(1, "find the remote on the table");
  a.send(2, "find the sofa");
  auto q = a.next();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->query_id, 2u);
  EXPECT_EQ(q->texts[0], "sofa");
}

TEST(DecomposeStage, BadInstructionsAreRejectedAndCounted) {
  DecomposeRig rig(sync());
  rig.send(0, "find the remote");  // query_id 0 is reserved
  rig.exec.step();
  rig.send(1, "");  // no target
  rig.exec.step();
  rig.send(2, std::string(5000, 'a'));  // too long
  rig.exec.step();
  rig.send(3, "find the sofa");
  rig.exec.step();
  rig.send(3, "find the sofa");  // duplicate (re-delivery)
  rig.exec.step();
  EXPECT_EQ(rig.stage->health().snapshot().rejected, 4u);
  EXPECT_EQ(rig.stage->failed(), 2u);
  auto q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->query_id, 3u);
  EXPECT_FALSE(rig.out.take());
  // A restarted mission counts from 1 again: a new text under an old id is a new instruction.
  rig.send(3, "find the table");
  rig.exec.step();
  q = rig.out.take();
  ASSERT_TRUE(q);
  EXPECT_EQ(q->texts[0], "table");
}

TEST(DecomposeStage, LvlmBackendFallsBackToTheRulesWhenTheServerIsUnreachable) {
  DecomposeStageConfig c = sync();
  c.backend = DecomposeBackend::kLvlm;
  c.lvlm.base_url = "http://127.0.0.1:9/v1";  // discard port: nothing listens
  c.lvlm.max_attempts = 1;
  c.lvlm.http.connect_timeout_ms = 200;
  c.lvlm.http.total_timeout_ms = 300;
  DecomposeRig lvlm(c);
  DecomposeRig rules(sync());
  lvlm.send(1, "find the remote on the table");
  rules.send(1, "find the remote on the table");
  auto ql = lvlm.next();
  auto qr = rules.next();
  ASSERT_TRUE(ql);
  ASSERT_TRUE(qr);
  EXPECT_EQ(ql->texts, qr->texts);
  EXPECT_EQ(ql->embeddings, qr->embeddings);
  EXPECT_EQ(ql->decomposition.source, "rules");
}

TEST(DecomposeStage, BadLanguageFolderIsAnError) {
  DecomposeStageConfig c;
  c.lexicon_path = "/nonexistent/lexicon.yaml";
  EXPECT_FALSE(makeSimDecomposeStage("decompose", c, testing::makeTwoRemotesRoom(), {}).hasValue());
}

// Issue 17: with apply_relations the related texts of the mapped non-proximity relations that
// are not in Q are encoded as relation texts; DIV-Nav as published (false) gets none.
TEST(DecomposeStage, RelationTextsOfTheNonProximityRelationsAreEncodedWhenAsked) {
  DecomposeRig rig(sync());
  auto q = rig.decomposeNow(1, "find the cup not in the kitchen");
  ASSERT_TRUE(q);
  ASSERT_TRUE(q->validate().isOk()) << q->validate().toString();
  EXPECT_EQ(q->texts, std::vector<std::string>{"cup"});
  EXPECT_EQ(q->relation_texts, std::vector<std::string>{"kitchen"});
  EXPECT_EQ(q->relation_embeddings.size(), static_cast<std::size_t>(q->embedding_dim));
  EXPECT_TRUE(q->apply_relations);
  ASSERT_EQ(q->decomposition.relations.size(), 1u);
  EXPECT_EQ(q->decomposition.relations[0].kind, RelationKind::kNegativeContainment);

  auto p = rig.decomposeNow(2, "find the cup not in the kitchen", false);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->texts, std::vector<std::string>{"cup"});
  EXPECT_TRUE(p->relation_texts.empty());
  EXPECT_TRUE(p->relation_embeddings.empty());
  EXPECT_FALSE(p->apply_relations);
  EXPECT_EQ(p->decomposition.relations.size(), 1u);  // typed all the same (additive)
}

// "between" keeps its two texts in Q (proximity, as published): no extra relation text.
TEST(DecomposeStage, ARelationWhoseTextsAreInQNeedsNoRelationText) {
  DecomposeRig rig(sync());
  auto q = rig.decomposeNow(1, "find the lamp between the sofa and the tv");
  ASSERT_TRUE(q);
  EXPECT_TRUE(q->relation_texts.empty());
  ASSERT_EQ(q->decomposition.relations.size(), 1u);
  EXPECT_EQ(q->decomposition.relations[0].kind, RelationKind::kBetween);
}

// An instruction the rules do not understand is answered (not rejected): no texts, the reason.
TEST(DecomposeStage, ANotUnderstoodInstructionIsPublishedWithItsReason) {
  DecomposeRig rig(sync());
  auto q = rig.decomposeNow(1, "can you help me with my taxes");
  ASSERT_TRUE(q);
  EXPECT_TRUE(q->validate().isOk()) << q->validate().toString();
  EXPECT_FALSE(q->decomposition.understood);
  EXPECT_FALSE(q->decomposition.not_understood_reason.empty());
  EXPECT_TRUE(q->texts.empty());
  EXPECT_EQ(rig.stage->health().snapshot().rejected, 0u);
}

}  // namespace
}  // namespace divnav::graph
