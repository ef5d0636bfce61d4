#pragma once
/// @file decompose_stage.hpp
/// Instruction decomposition (paper III-C, issue 5): InstructionMsg on `instruction` -> QuerySetMsg
/// on `query_set` with the same query_id: the decomposition's query set Q (primary first) in the
/// instruction's QueryScope (kPrimary: the primary alone, for the OneMap baseline), one unit text
/// embedding per text from a TextEncoder in the patch embeddings' space, and the full
/// Decomposition (validation needs it).
///
/// Backends: the rule-based decomposer (default, offline) or the LVLM decomposer (OpenAI-compatible
/// chat completions with a JSON schema; every LVLM failure falls back to the rules inside it).
///
/// Asynchronous by default: tick() only hands the instruction to the stage's worker thread through
/// a lock-free SPSC ring and publishes results the worker has finished, so a slow LVLM never delays
/// the fixed-rate loop. Latency (instruction taken by tick() -> result ready, CLOCK_MONOTONIC) is
/// logged per request and kept in latency(). `synchronous: true` does the work inside tick() for
/// deterministic lockstep runs (evaluation): the query set is published in the tick that took the
/// instruction.
///
/// Input rules: query_id 0, the same instruction again (same query_id and text: a re-delivery),
/// or an instruction the decomposer refuses (empty, too long, no target) is rejected and counted
/// (nothing published); when more than kMaxPending instructions wait, the newest is rejected
/// ("busy"). The same query_id with another text is a new instruction (a restarted mission counts
/// from 1 again). A result of an instruction overtaken by a newer one is dropped (the mission has
/// moved on).

#include <cstdint>
#include <memory>
#include <string>

#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/language/decomposer.hpp"
#include "divnav/language/lvlm_client.hpp"
#include "divnav/language/rule_decomposer.hpp"
#include "divnav/perception/text_encoder.hpp"

namespace divnav::graph {

namespace detail {
struct DecomposeJob;
struct DecomposeResult;
class DecomposeWorker;
}  // namespace detail

enum class DecomposeBackend { kRules, kLvlm };

struct DecomposeStageConfig {
  DecomposeBackend backend = DecomposeBackend::kRules;
  std::string language_dir;  ///< Lexicon and prompts; "" = findLanguageDataDir() default.
  std::string lexicon_path;  ///< "" = <language_dir>/lexicon.yaml.
  RuleDecomposerConfig rules;
  LvlmConfig lvlm;           ///< kLvlm only.
  bool synchronous = false;  ///< Work inside tick() (deterministic lockstep runs).
};

/// Request -> result latency of an asynchronous stage (tick thread; read between ticks).
struct LatencyStats {
  std::uint64_t count = 0;
  std::int64_t last_ns = 0;
  std::int64_t max_ns = 0;
  std::int64_t total_ns = 0;
  double meanMs() const noexcept {
    return count ? 1e-6 * static_cast<double>(total_ns) / count : 0;
  }
  void add(std::int64_t ns) noexcept {
    ++count;
    last_ns = ns;
    total_ns += ns;
    if (ns > max_ns) max_ns = ns;
  }
};

/// Builds the configured decomposer (rule-based, or LVLM with the rules as its fallback).
Expected<std::unique_ptr<Decomposer>> makeDecomposer(const DecomposeStageConfig& config);

class DecomposeStage final : public dataflow::Stage {
 public:
  static constexpr std::size_t kMaxPending = 8;

  /// `text` must be thread safe in the asynchronous mode (the worker calls it); `keep_alive` holds
  /// what the encoder refers to (the simulated scene), may be null.
  DecomposeStage(std::string name, const DecomposeStageConfig& config,
                 std::unique_ptr<Decomposer> decomposer, std::shared_ptr<TextEncoder> text,
                 std::shared_ptr<const void> keep_alive = nullptr);
  ~DecomposeStage() override;
  /// The decomposer from the config.
  static Expected<std::unique_ptr<DecomposeStage>> create(
      std::string name, const DecomposeStageConfig& config, std::shared_ptr<TextEncoder> text,
      std::shared_ptr<const void> keep_alive = nullptr);

  Status connect(dataflow::Bus& bus) override;
  /// Starts the worker thread (asynchronous mode).
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;
  /// Joins the worker; instructions still waiting are dropped (logged).
  void stop() override;

  const LatencyStats& latency() const noexcept { return latency_; }
  std::uint64_t published() const noexcept { return published_; }
  std::uint64_t failed() const noexcept { return failed_; }
  bool synchronous() const noexcept { return config_.synchronous; }

 private:
  void publishResult(detail::DecomposeResult& r);

  DecomposeStageConfig config_;
  std::shared_ptr<const void> keep_alive_;
  std::shared_ptr<TextEncoder> text_;
  std::unique_ptr<Decomposer> decomposer_;  ///< Worker thread only (tick thread when synchronous).
  std::unique_ptr<detail::DecomposeWorker> worker_;
  dataflow::Subscription<dataflow::InstructionMsg> instructions_;
  dataflow::Publisher<dataflow::QuerySetMsg> out_;
  std::uint64_t last_query_id_ = 0;
  std::string last_text_;
  std::uint64_t seq_ = 0;  ///< Accepted instructions; a result of an older one is dropped.
  std::uint64_t in_flight_ = 0;
  LatencyStats latency_;
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace divnav::graph
