// `divnav decompose "TEXT" [--lvlm URL --model NAME] [--lexicon FILE]`: prints the decomposition
// of an instruction as JSON (rule-based offline; an OpenAI-compatible LVLM with --lvlm).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <string>

#include "command_registry.hpp"
#include "divnav/language/decomposition_json.hpp"
#include "divnav/language/lvlm_decomposer.hpp"
#include "divnav/language/prompt_template.hpp"
#include "divnav/language/rule_decomposer.hpp"

namespace {

struct DecomposeOptions {
  std::string instruction;
  std::string lvlm_url;
  std::string model;
  std::string api_key_env = "DIVNAV_LVLM_API_KEY";
  std::string lexicon;
  std::string data_dir;
  long timeout_ms = 1900;
  int max_tokens = 256;
  bool report = false;
};

DecomposeOptions& options() {
  static DecomposeOptions o;
  return o;
}

int runDecompose() {
  const DecomposeOptions& o = options();
  auto dir = divnav::findLanguageDataDir(o.data_dir);
  std::string lexicon_path = o.lexicon;
  if (lexicon_path.empty()) {
    if (!dir) {
      spdlog::error("{}", dir.status().toString());
      return 2;
    }
    lexicon_path = *dir + "/lexicon.yaml";
  }
  auto lexicon = divnav::Lexicon::loadFile(lexicon_path);
  if (!lexicon) {
    spdlog::error("{}", lexicon.status().toString());
    return 2;
  }
  divnav::RuleDecomposer rules(std::move(*lexicon));

  divnav::Expected<divnav::Decomposition> result =
      divnav::Status(divnav::ErrorCode::kInternal, "not run");
  std::string fallback_reason;
  if (o.lvlm_url.empty()) {
    result = rules.decompose(o.instruction);
  } else {
    if (!dir) {
      spdlog::error("{}", dir.status().toString());
      return 2;
    }
    auto prompts = divnav::PromptSet::load(*dir, "decompose");
    if (!prompts) {
      spdlog::error("{}", prompts.status().toString());
      return 2;
    }
    divnav::LvlmConfig config;
    config.base_url = o.lvlm_url;
    config.model = o.model;
    config.api_key_env = o.api_key_env;
    config.max_tokens = o.max_tokens;
    config.http.total_timeout_ms = o.timeout_ms;
    divnav::LvlmDecomposer lvlm(std::make_unique<divnav::LvlmClient>(config), std::move(rules),
                                std::move(*prompts));
    auto report = lvlm.decomposeWithReport(o.instruction);
    if (report) {
      fallback_reason = report->fallback_reason;
      result = std::move(report->decomposition);
    } else {
      result = report.status();
    }
  }
  if (!result) {
    spdlog::error("{}", result.status().toString());
    return 1;
  }
  if (o.report && !o.lvlm_url.empty()) {
    std::cerr << "lvlm: "
              << (fallback_reason.empty() ? "result used" : "not used: " + fallback_reason) << "\n";
  }
  std::cout << divnav::decompositionToJsonString(*result, 2) << "\n";
  return 0;
}

void setupDecompose(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "decompose", "Decompose an instruction into the targets and query set Q (prints JSON)");
  DecomposeOptions& o = options();
  cmd->add_option("instruction", o.instruction, "The instruction, e.g. \"the cup on the table\"")
      ->required();
  cmd->add_option("--lvlm", o.lvlm_url,
                  "Base URL of an OpenAI-compatible API (e.g. http://127.0.0.1:8080/v1); "
                  "without it the rule-based decomposer is used");
  cmd->add_option("--model", o.model, "Model name sent to the LVLM");
  cmd->add_option("--api-key-env", o.api_key_env,
                  "Environment variable that holds the API key (default DIVNAV_LVLM_API_KEY)");
  cmd->add_option("--lexicon", o.lexicon, "Lexicon YAML file (default: <data dir>/lexicon.yaml)");
  cmd->add_option("--data-dir", o.data_dir,
                  "Folder with lexicon, prompts and schemas (default $DIVNAV_LANGUAGE_DIR or "
                  "deploy/language)");
  cmd->add_option("--timeout-ms", o.timeout_ms, "Total LVLM request timeout")
      ->check(CLI::Range(1L, 600000L));
  cmd->add_option("--max-tokens", o.max_tokens, "LVLM max_tokens")->check(CLI::Range(16, 8192));
  cmd->add_flag("--report", o.report,
                "Say on stderr whether the LVLM result was used, and why not");
  cmd->callback([] { divnav::cli::setExitCode(runDecompose()); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupDecompose);
