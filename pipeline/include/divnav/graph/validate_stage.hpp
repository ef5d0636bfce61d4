#pragma once
/// @file validate_stage.hpp
/// Candidate validation (paper III-E step V, issue 5): ValidationRequestMsg on
/// `validation_request` -> ValidationResultMsg on `validation_result` (same request_id and
/// query_id). Backends: the simulated validator (SIMULATION, offline: reads the request's label
/// image and the scene's recorded relations) or the LVLM validator (the RGB frame as a base64 data
/// URL in the chat content, strict JSON reply).
///
/// Same asynchronous pattern as DecomposeStage: tick() hands requests to a worker thread through a
/// lock-free SPSC ring and publishes finished results; `synchronous: true` validates inside tick()
/// (deterministic lockstep runs). Every failure is an answer, never a crash: a backend error
/// (timeout, unreachable, malformed reply, bad image), a full queue ("busy"), a request without
/// its image, or a result not back within `timeout_s` (the late result is dropped when it comes)
/// gives ok = false with the reason. latency_ns = request taken by tick() -> result published.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "divnav/dataflow/stage.hpp"
#include "divnav/dataflow/validation_msgs.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/language/lvlm_client.hpp"
#include "divnav/language/lvlm_validator.hpp"
#include "divnav/language/validator.hpp"

namespace divnav::graph {

namespace detail {
struct ValidateJob;
struct ValidateResult;
class ValidateWorker;
}  // namespace detail

struct ValidateStageConfig {
  bool synchronous = false;
  /// Asynchronous mode: a request with no result after this long is answered ok = false
  /// ("timeout"); 0 = no stage deadline (the backend's own timeouts still apply).
  double timeout_s = 30.0;
};

class ValidateStage final : public dataflow::Stage {
 public:
  static constexpr std::size_t kMaxPending = 8;

  /// `keep_alive` holds what the validator refers to (the simulated scene); may be null.
  ValidateStage(std::string name, const ValidateStageConfig& config,
                std::unique_ptr<Validator> validator,
                std::shared_ptr<const void> keep_alive = nullptr);
  ~ValidateStage() override;
  /// The LVLM validator (prompts "validate" from the language data folder; "" = default).
  static Expected<std::unique_ptr<ValidateStage>> createLvlm(
      std::string name, const ValidateStageConfig& config, const LvlmConfig& lvlm,
      const std::string& language_dir = "", const LvlmValidatorConfig& validator = {});

  Status connect(dataflow::Bus& bus) override;
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;
  void stop() override;

  const LatencyStats& latency() const noexcept { return latency_; }
  std::uint64_t published() const noexcept { return published_; }
  std::uint64_t failed() const noexcept { return failed_; }  ///< Results with ok = false.
  std::uint64_t timedOut() const noexcept { return timed_out_; }
  /// Requests handed to the worker whose result has not come back (timed-out ones included).
  std::size_t outstanding() const noexcept { return waiting_.size(); }

 private:
  struct Waiting {
    std::uint64_t request_id = 0;
    std::uint64_t query_id = 0;
    dataflow::MsgHeader header;
    std::int64_t taken_ns = 0;
    bool answered = false;  ///< Timed out and answered; the late result is dropped.
  };
  void publish(const dataflow::MsgHeader& header, std::uint64_t request_id, std::uint64_t query_id,
               const Expected<ValidationResult>& result, std::int64_t taken_ns);

  ValidateStageConfig config_;
  std::shared_ptr<const void> keep_alive_;
  std::unique_ptr<Validator> validator_;  ///< Worker thread only (tick thread when synchronous).
  std::unique_ptr<detail::ValidateWorker> worker_;
  dataflow::Subscription<dataflow::ValidationRequestMsg> requests_;
  dataflow::Publisher<dataflow::ValidationResultMsg> out_;
  std::vector<Waiting> waiting_;
  LatencyStats latency_;
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
  std::uint64_t timed_out_ = 0;
};

}  // namespace divnav::graph
