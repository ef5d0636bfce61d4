// The validate stage: the simulated validator on a rendered frame (synchronous and asynchronous),
// and every failure as ok = false with the reason: a scripted failing backend, an unreachable LVLM,
// a request without its image, a backend slower than the stage deadline.
#include "divnav/graph/validate_stage.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/language/lexicon.hpp"
#include "divnav/language/prompt_template.hpp"
#include "divnav/language/rule_decomposer.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/renderer.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "io_stage_fixtures.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;

/// A backend scripted to fail (or to block until released).
class ScriptedValidator final : public Validator {
 public:
  explicit ScriptedValidator(Status failure) : failure_(std::move(failure)) {}
  Expected<ValidationResult> validate(const ValidationRequest&) override {
    ++calls;
    while (block.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (!failure_) return failure_;
    return ValidationResult{true, true, "scripted yes"};
  }
  std::atomic<bool> block{false};
  std::atomic<int> calls{0};

 private:
  Status failure_;
};

Decomposition decompose(const std::string& text) {
  auto dir = findLanguageDataDir();
  EXPECT_TRUE(dir.hasValue());
  auto lex = Lexicon::loadFile(*dir + "/lexicon.yaml");
  EXPECT_TRUE(lex.hasValue());
  RuleDecomposer rules(std::move(*lex));
  auto d = rules.decompose(text);
  EXPECT_TRUE(d.hasValue()) << d.status().toString();
  return d ? *d : Decomposition{};
}

struct ValidateRig {
  explicit ValidateRig(std::unique_ptr<ValidateStage> s)
      : stage(std::move(s)), exec(clock, 100'000'000) {
    EXPECT_TRUE(stage->connect(bus).isOk());
    in = *bus.advertise<ValidationRequestMsg>(topics::kValidationRequest.name,
                                              topics::kValidationRequest.kind, "test");
    out = *bus.subscribe<ValidationResultMsg>(topics::kValidationResult.name,
                                              topics::kValidationResult.kind, Delivery::kQueue);
    bus.freeze();
    exec.add(*stage);
    EXPECT_TRUE(exec.start().isOk());
  }
  ~ValidateRig() { exec.stop(); }
  /// A frame from (0.6, 2.0) looking along +x at the table and its remote (id 6).
  void send(std::uint64_t id, const std::string& instruction, bool with_image = true) {
    const auto scene = testing::makeTwoRemotesRoom();
    auto renderer = sim::Renderer::create(*scene, sim::RendererConfig{});
    ASSERT_TRUE(renderer.hasValue());
    sim::SimFrame f;
    ASSERT_TRUE(renderer->render(sim::cameraPose({0.6, 2.0, 0.0}, sim::AgentConfig{}), f).isOk());
    Loan<ValidationRequestMsg> m = in.loan();
    ASSERT_TRUE(m);
    m->request_id = id;
    m->query_id = 7;
    m->header.source_seq = 100 + id;
    m->instruction = instruction;
    m->decomposition = decompose(instruction);
    if (with_image) {
      m->width_px = f.width_px;
      m->height_px = f.height_px;
      m->rgb = f.rgb;
      m->labels = f.instance_id;
    } else {
      m->width_px = 0;
      m->height_px = 0;
      m->rgb.clear();
      m->labels.clear();
    }
    // The remote's pixel box.
    PixelBox b{f.width_px, f.height_px, 0, 0};
    for (int v = 0; v < f.height_px; ++v) {
      for (int u = 0; u < f.width_px; ++u) {
        if (f.instance_id[static_cast<std::size_t>(v * f.width_px + u)] != 6) continue;
        b.x_min_px = std::min(b.x_min_px, u);
        b.y_min_px = std::min(b.y_min_px, v);
        b.x_max_px = std::max(b.x_max_px, u + 1);
        b.y_max_px = std::max(b.y_max_px, v + 1);
      }
    }
    ASSERT_LT(b.x_min_px, b.x_max_px);
    m->box = b;
    in.publish(std::move(m));
  }
  MessageRef<ValidationResultMsg> next() {
    for (int i = 0; i < 20000; ++i) {
      exec.step();
      if (auto r = out.take()) return r;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return {};
  }
  runtime::SimulatedClock clock;
  Bus bus;
  std::unique_ptr<ValidateStage> stage;
  LockstepExecutor exec;
  Publisher<ValidationRequestMsg> in;
  Subscription<ValidationResultMsg> out;
};

sim::SimValidatorConfig noiseless() {
  sim::SimValidatorConfig c;
  c.false_accept_rate = 0.0;
  c.false_reject_rate = 0.0;
  return c;
}

std::unique_ptr<ValidateStage> simStage(bool synchronous) {
  ValidateStageConfig c;
  c.synchronous = synchronous;
  auto s = makeSimValidateStage("validate", c, testing::makeTwoRemotesRoom(), noiseless());
  EXPECT_TRUE(s.hasValue()) << s.status().toString();
  return std::move(*s);
}

TEST(ValidateStage, SimulatedValidatorChecksTheRelationSynchronously) {
  ValidateRig rig(simStage(true));
  rig.send(1, "find the remote on the table");
  rig.exec.step();
  auto r = rig.out.take();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->request_id, 1u);
  EXPECT_EQ(r->query_id, 7u);
  EXPECT_EQ(r->header.source_seq, 101u);
  EXPECT_TRUE(r->ok) << r->reason;
  EXPECT_TRUE(r->confirmed()) << r->reason;
  rig.send(2, "find the remote on the sofa");  // the remote in view is on the table
  rig.exec.step();
  r = rig.out.take();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok);
  EXPECT_TRUE(r->primary_present);
  EXPECT_FALSE(r->constraint_holds) << r->reason;
}

TEST(ValidateStage, AsynchronousGivesTheSameAnswers) {
  ValidateRig rig(simStage(false));
  rig.send(1, "find the remote on the table");
  auto r = rig.next();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->confirmed()) << r->reason;
  rig.send(2, "find the remote on the sofa");
  r = rig.next();
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok);
  EXPECT_FALSE(r->confirmed());
  EXPECT_EQ(rig.stage->latency().count, 2u);
}

TEST(ValidateStage, ScriptedFailingBackendGivesOkFalseWithTheReason) {
  for (const bool synchronous : {true, false}) {
    ValidateStageConfig c;
    c.synchronous = synchronous;
    ValidateRig rig(std::make_unique<ValidateStage>(
        "validate", c,
        std::make_unique<ScriptedValidator>(Status(ErrorCode::kTimeout, "model took too long"))));
    rig.send(5, "find the remote on the table");
    auto r = rig.next();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->request_id, 5u);
    EXPECT_FALSE(r->ok);
    EXPECT_FALSE(r->confirmed());
    EXPECT_NE(r->reason.find("model took too long"), std::string::npos) << r->reason;
    EXPECT_EQ(rig.stage->failed(), 1u);
  }
}

TEST(ValidateStage, UnreachableLvlmGivesOkFalse) {
  LvlmConfig lvlm;
  lvlm.base_url = "http://127.0.0.1:9/v1";
  lvlm.max_attempts = 1;
  lvlm.http.connect_timeout_ms = 200;
  lvlm.http.total_timeout_ms = 300;
  auto s = ValidateStage::createLvlm("validate", ValidateStageConfig{}, lvlm);
  ASSERT_TRUE(s.hasValue()) << s.status().toString();
  ValidateRig rig(std::move(*s));
  rig.send(1, "find the remote on the table");
  auto r = rig.next();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
  EXPECT_FALSE(r->reason.empty());
}

TEST(ValidateStage, RequestWithoutAnImageGivesOkFalse) {
  ValidateRig rig(simStage(true));
  rig.send(1, "find the remote on the table", false);
  rig.exec.step();
  auto r = rig.out.take();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
  EXPECT_NE(r->reason.find("image"), std::string::npos) << r->reason;
}

TEST(ValidateStage, SlowBackendTimesOutAndItsLateResultIsDropped) {
  ValidateStageConfig c;
  c.timeout_s = 0.02;
  auto backend = std::make_unique<ScriptedValidator>(Status::ok());
  ScriptedValidator* raw = backend.get();
  raw->block = true;
  ValidateRig rig(std::make_unique<ValidateStage>("validate", c, std::move(backend)));
  rig.send(1, "find the remote on the table");
  auto r = rig.next();
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
  EXPECT_EQ(r->query_id, 7u);
  EXPECT_NE(r->reason.find("no answer within"), std::string::npos) << r->reason;
  EXPECT_EQ(rig.stage->timedOut(), 1u);
  raw->block = false;
  // The late "yes" for request 1 comes back to the stage and is dropped, never published.
  for (int i = 0; i < 20000 && rig.stage->outstanding() > 0; ++i) {
    rig.exec.step();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  EXPECT_EQ(rig.stage->outstanding(), 0u);
  EXPECT_EQ(raw->calls.load(), 1);
  EXPECT_FALSE(rig.out.take());
  EXPECT_EQ(rig.stage->published(), 1u);
}

}  // namespace
}  // namespace divnav::graph
