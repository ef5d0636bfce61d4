// Latency of the io stages in lockstep (SIMULATION for sim/encode/detect and the simulated
// validator). The decompose / validate numbers are request -> result published, including the
// worker hand-over in the asynchronous mode; the LVLM ones go through HTTP to a scripted local
// server (no model: the plumbing cost only).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/detect_stage.hpp"
#include "divnav/graph/encode_stage.hpp"
#include "divnav/graph/validate_stage.hpp"
#include "divnav/sim_stages/sim_stage.hpp"
#include "divnav/sim_stages/simulated_stages.hpp"
#include "scripted_server.hpp"

namespace {

using namespace divnav;
using namespace divnav::graph;
using namespace divnav::dataflow;
using nlohmann::json;

std::shared_ptr<const sim::Scene> scene() {
  static auto s = *loadSimScene(SimSceneSource{});
  return s;
}

void BM_SimEncodeDetectStep(benchmark::State& state) {
  SimStageConfig sc;
  auto sim = *SimStage::create("sim", sc, scene());
  auto enc = *makeSimEncodeStage("encode", scene(), sim::SimEncoderConfig{});
  auto det = *makeSimDetectStage("detect", DetectStageConfig{}, scene(), {});
  Bus bus;
  (void)sim->connect(bus);
  (void)enc->connect(bus);
  (void)det->connect(bus);
  auto q = *bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "bench");
  auto act = *bus.advertise<ActionMsg>(topics::kAction.name, topics::kAction.kind, "bench");
  bus.freeze();
  runtime::SimulatedClock clock;
  LockstepExecutor exec(clock, 100'000'000);
  exec.add(*sim);
  exec.add(*enc);
  exec.add(*det);
  (void)exec.start();
  if (auto l = q.loan()) {
    l->query_id = 1;
    l->texts = {"chair"};
    l->embedding_dim = 768;
    l->embeddings.assign(768, 1.0f / std::sqrt(768.0f));
    q.publish(std::move(l));
  }
  std::uint64_t id = 0;
  for (auto _ : state) {
    if (auto a = act.loan()) {
      a->action_id = ++id;
      a->kind = id % 4 == 0 ? ActionKind::kTurnLeft : ActionKind::kMoveForward;
      act.publish(std::move(a));
    }
    exec.step();
  }
  state.counters["frames"] = static_cast<double>(sim->framesPublished());
}
BENCHMARK(BM_SimEncodeDetectStep)->Unit(benchmark::kMillisecond);

template <typename Req, typename Res>
struct Rig {
  explicit Rig(dataflow::Stage& stage, const topics::TopicName& in_t,
               const topics::TopicName& out_t)
      : exec(clock, 100'000'000) {
    (void)stage.connect(bus);
    in = *bus.advertise<Req>(in_t.name, in_t.kind, "bench");
    out = *bus.subscribe<Res>(out_t.name, out_t.kind, Delivery::kQueue);
    bus.freeze();
    exec.add(stage);
    (void)exec.start();
  }
  ~Rig() { exec.stop(); }
  bool roundTrip() {
    // Spin first (fast backends), then poll every millisecond, for at most about 3 minutes.
    for (int i = 0; i < 200'000; ++i) {
      exec.step();
      if (out.take()) return true;
    }
    for (int i = 0; i < 180'000; ++i) {
      exec.step();
      if (out.take()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  runtime::SimulatedClock clock;
  Bus bus;
  LockstepExecutor exec;
  Publisher<Req> in;
  Subscription<Res> out;
};

void decompose(benchmark::State& state, DecomposeStageConfig c, test::ScriptedServer* server) {
  auto stage = *makeSimDecomposeStage("decompose", c, scene(), {});
  Rig<InstructionMsg, QuerySetMsg> rig(*stage, topics::kInstruction, topics::kQuerySet);
  const json reply = {
      {"primary", "remote"},
      {"targets",
       {{{"text", "remote"}, {"kind", "explicit"}, {"relation", ""}, {"primary", true}},
        {{"text", "table"}, {"kind", "explicit"}, {"relation", "on"}, {"primary", false}}}}};
  std::uint64_t id = 0;
  for (auto _ : state) {
    if (server != nullptr) server->pushContent(reply.dump());
    if (auto m = rig.in.loan()) {
      m->query_id = ++id;
      m->text = "find the remote on the table";
      rig.in.publish(std::move(m));
    }
    if (!rig.roundTrip()) state.SkipWithError("no query set");
  }
  state.counters["stage_latency_mean_ms"] = stage->latency().meanMs();
  state.counters["stage_latency_max_ms"] = 1e-6 * static_cast<double>(stage->latency().max_ns);
}

void BM_DecomposeRulesSync(benchmark::State& state) {
  DecomposeStageConfig c;
  c.synchronous = true;
  decompose(state, c, nullptr);
}
BENCHMARK(BM_DecomposeRulesSync)->Unit(benchmark::kMillisecond);

void BM_DecomposeRulesAsync(benchmark::State& state) {
  decompose(state, DecomposeStageConfig{}, nullptr);
}
BENCHMARK(BM_DecomposeRulesAsync)->Unit(benchmark::kMillisecond);

void BM_DecomposeLvlmScriptedServerAsync(benchmark::State& state) {
  test::ScriptedServer server;
  DecomposeStageConfig c;
  c.backend = DecomposeBackend::kLvlm;
  c.lvlm.base_url = server.baseUrl();
  c.lvlm.model = "scripted";
  decompose(state, c, &server);
}
BENCHMARK(BM_DecomposeLvlmScriptedServerAsync)->Unit(benchmark::kMillisecond);

void validate(benchmark::State& state, std::unique_ptr<ValidateStage> stage,
              test::ScriptedServer* server) {
  Rig<ValidationRequestMsg, ValidationResultMsg> rig(*stage, topics::kValidationRequest,
                                                     topics::kValidationResult);
  auto renderer = *sim::Renderer::create(*scene(), sim::RendererConfig{});
  sim::SimFrame f;
  auto start = *findFreeStart(*scene(), sim::AgentConfig{});
  (void)renderer.render(sim::cameraPose(start, sim::AgentConfig{}), f);
  std::uint64_t id = 0;
  for (auto _ : state) {
    if (server != nullptr) {
      server->pushContent(
          json{{"primary_present", true}, {"constraint_holds", true}, {"reason", "scripted"}}
              .dump());
    }
    if (auto m = rig.in.loan()) {
      m->request_id = ++id;
      m->query_id = 1;
      m->instruction = "find the chair";
      m->decomposition.primary = "chair";
      m->decomposition.query_set = {"chair"};
      m->decomposition.targets = {
          DecomposedTarget{"chair", TargetKind::kExplicit, true, "", true, {}}};
      m->width_px = f.width_px;
      m->height_px = f.height_px;
      m->rgb = f.rgb;
      m->labels = f.instance_id;
      m->box = PixelBox{64, 64, 192, 192};
      rig.in.publish(std::move(m));
    }
    if (!rig.roundTrip()) state.SkipWithError("no result");
  }
  state.counters["stage_latency_mean_ms"] = stage->latency().meanMs();
  state.counters["failed"] = static_cast<double>(stage->failed());
}

void BM_ValidateSimSync(benchmark::State& state) {
  ValidateStageConfig c;
  c.synchronous = true;
  validate(state, *makeSimValidateStage("validate", c, scene(), {}), nullptr);
}
BENCHMARK(BM_ValidateSimSync)->Unit(benchmark::kMillisecond);

void BM_ValidateSimAsync(benchmark::State& state) {
  validate(state, *makeSimValidateStage("validate", ValidateStageConfig{}, scene(), {}), nullptr);
}
BENCHMARK(BM_ValidateSimAsync)->Unit(benchmark::kMillisecond);

void BM_ValidateLvlmScriptedServerAsync(benchmark::State& state) {
  test::ScriptedServer server;
  LvlmConfig lvlm;
  lvlm.base_url = server.baseUrl();
  lvlm.model = "scripted";
  validate(state, *ValidateStage::createLvlm("validate", ValidateStageConfig{}, lvlm), &server);
}
BENCHMARK(BM_ValidateLvlmScriptedServerAsync)->Unit(benchmark::kMillisecond);

// A real server (e.g. deploy/llama-server-test.sh's llama-server): only when DIVNAV_BENCH_LVLM_URL
// is set (".../v1"). 3 requests each; a model without vision makes validate fail fast (ok=false).
void registerRealServer() {
  const char* url = std::getenv("DIVNAV_BENCH_LVLM_URL");
  if (url == nullptr) return;
  const std::string base(url);
  benchmark::RegisterBenchmark("BM_DecomposeLvlmRealServerAsync",
                               [base](benchmark::State& state) {
                                 DecomposeStageConfig c;
                                 c.backend = DecomposeBackend::kLvlm;
                                 c.lvlm.base_url = base;
                                 c.lvlm.max_attempts = 1;
                                 c.lvlm.max_tokens = 400;
                                 c.lvlm.http.total_timeout_ms = 120000;
                                 decompose(state, c, nullptr);
                               })
      ->Iterations(3)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(
      "BM_ValidateLvlmRealServerAsync",
      [base](benchmark::State& state) {
        LvlmConfig lvlm;
        lvlm.base_url = base;
        lvlm.max_attempts = 1;
        lvlm.http.total_timeout_ms = 120000;
        validate(state, *ValidateStage::createLvlm("validate", ValidateStageConfig{}, lvlm),
                 nullptr);
      })
      ->Iterations(3)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::warn);  // the stages log every request at info
  registerRealServer();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
