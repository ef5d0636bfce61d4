// bm_language: rule-based decomposition, lexicon loading, LVLM reply parsing, JSON output.
//   build-*/bench/language/bm_language --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "divnav/language/decomposition_json.hpp"
#include "divnav/language/lvlm_decomposer.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace {

const std::string kLexiconPath = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";

const std::vector<std::string> kInstructions = {
    "find the remote on the table",
    "the blue rug inside the bathroom",
    "the room is on fire!",
    "the rug not in the bathroom",
    "Find me the birthday robot with his Christmas tree",
    "a towel",
    "the vase between the lamp and the clock",
    "the red rug not in the bedroom but in the hallway",
};

divnav::RuleDecomposer makeRules() {
  auto lex = divnav::Lexicon::loadFile(kLexiconPath);
  if (!lex) std::abort();
  return divnav::RuleDecomposer(std::move(*lex));
}

void BM_RuleDecompose(benchmark::State& state) {
  const divnav::RuleDecomposer rules = makeRules();
  const std::string& text = kInstructions[static_cast<std::size_t>(state.range(0))];
  for (auto _ : state) {
    auto d = rules.decomposeConst(text);
    benchmark::DoNotOptimize(d);
  }
  state.SetLabel(text);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RuleDecompose)->DenseRange(0, static_cast<int>(kInstructions.size()) - 1);

void BM_RuleDecomposeMaxLength(benchmark::State& state) {
  const divnav::RuleDecomposer rules = makeRules();
  std::string text = "the cup";
  while (text.size() + 13 <= 1024) text += " on the table";
  for (auto _ : state) {
    auto d = rules.decomposeConst(text);
    benchmark::DoNotOptimize(d);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_RuleDecomposeMaxLength);

void BM_LexiconLoad(benchmark::State& state) {
  for (auto _ : state) {
    auto lex = divnav::Lexicon::loadFile(kLexiconPath);
    benchmark::DoNotOptimize(lex);
  }
}
BENCHMARK(BM_LexiconLoad)->Unit(benchmark::kMicrosecond);

void BM_ParseLvlmReply(benchmark::State& state) {
  const divnav::RuleDecomposer rules = makeRules();
  const std::string instruction = "find the remote on the table";
  const auto rules_result = rules.decomposeConst(instruction);
  const std::string reply =
      R"({"primary": "remote", "targets": [{"text": "remote", "kind": "explicit", "relation": "", )"
      R"("primary": true}, {"text": "table", "kind": "explicit", "relation": "on", "primary": false}]})";
  for (auto _ : state) {
    auto d = divnav::parseDecompositionReply(reply, instruction, rules, &rules_result.value(), {},
                                             "bench");
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_ParseLvlmReply);

void BM_DecompositionToJson(benchmark::State& state) {
  const auto d = makeRules().decomposeConst("the red rug not in the bedroom but in the hallway");
  for (auto _ : state) {
    auto s = divnav::decompositionToJsonString(d.value());
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_DecompositionToJson);

}  // namespace

BENCHMARK_MAIN();
