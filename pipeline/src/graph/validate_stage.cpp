#include "divnav/graph/validate_stage.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "divnav/dataflow/topics.hpp"
#include "divnav/language/prompt_template.hpp"
#include "io_async_worker.hpp"

namespace divnav::graph {

using namespace dataflow;

namespace detail {

struct ValidateJob {
  MessageRef<ValidationRequestMsg> request;  ///< Shared, read-only: no copy of the image.
  std::int64_t taken_ns = 0;
};

struct ValidateResult {
  MsgHeader header;
  std::uint64_t request_id = 0;
  std::uint64_t query_id = 0;
  std::int64_t taken_ns = 0;
  Status status;
  ValidationResult result;
};

class ValidateWorker : public AsyncWorker<ValidateJob, ValidateResult, ValidateStage::kMaxPending> {
};

}  // namespace detail

namespace {

Status checkRequest(const ValidationRequestMsg& r) {
  if (r.width_px <= 0 || r.height_px <= 0) {
    return {ErrorCode::kInvalidArgument, "request without an image"};
  }
  const std::size_t n = static_cast<std::size_t>(r.width_px) * r.height_px;
  if (r.rgb.size() != 3 * n && !(r.rgb.empty() && r.labels.size() == n)) {
    return {ErrorCode::kSizeMismatch, "rgb has " + std::to_string(r.rgb.size()) + " bytes for " +
                                          std::to_string(r.width_px) + "x" +
                                          std::to_string(r.height_px) + " pixels"};
  }
  if (!r.labels.empty() && r.labels.size() != n) {
    return {ErrorCode::kSizeMismatch, "label image size differs from the image"};
  }
  return Status::ok();
}

Expected<ValidationResult> runValidate(const ValidationRequestMsg& r, Validator& validator) {
  if (Status s = checkRequest(r); !s) return s;
  ValidationRequest req;
  req.image.rgb = RgbImageView{r.rgb.empty() ? nullptr : r.rgb.data(), r.width_px, r.height_px};
  req.image.labels =
      LabelImageView{r.labels.empty() ? nullptr : r.labels.data(), r.width_px, r.height_px};
  req.box = r.box;
  req.instruction = r.instruction;
  req.decomposition = r.decomposition;
  return validator.validate(req);
}

detail::ValidateResult toResult(const ValidationRequestMsg& r, std::int64_t taken_ns,
                                Expected<ValidationResult> v) {
  detail::ValidateResult out;
  out.header = r.header;
  out.request_id = r.request_id;
  out.query_id = r.query_id;
  out.taken_ns = taken_ns;
  if (v) {
    out.result = std::move(*v);
  } else {
    out.status = v.status();
  }
  return out;
}

}  // namespace

ValidateStage::ValidateStage(std::string name, const ValidateStageConfig& config,
                             std::unique_ptr<Validator> validator,
                             std::shared_ptr<const void> keep_alive)
    : Stage(std::move(name)),
      config_(config),
      keep_alive_(std::move(keep_alive)),
      validator_(std::move(validator)),
      worker_(std::make_unique<detail::ValidateWorker>()) {}

ValidateStage::~ValidateStage() { worker_->stop(); }

Expected<std::unique_ptr<ValidateStage>> ValidateStage::createLvlm(
    std::string name, const ValidateStageConfig& config, const LvlmConfig& lvlm,
    const std::string& language_dir, const LvlmValidatorConfig& validator) {
  auto dir = findLanguageDataDir(language_dir);
  if (!dir) return dir.status();
  auto prompts = PromptSet::load(*dir, "validate");
  if (!prompts) return prompts.status();
  return std::make_unique<ValidateStage>(
      std::move(name), config,
      std::make_unique<LvlmValidator>(std::make_unique<LvlmClient>(lvlm), std::move(*prompts),
                                      validator));
}

Status ValidateStage::connect(Bus& bus) {
  if (!validator_) {
    return {ErrorCode::kInvalidArgument, "validate stage '" + name() + "': no validator"};
  }
  if (!std::isfinite(config_.timeout_s) || config_.timeout_s < 0.0) {
    return {ErrorCode::kInvalidArgument, "validate stage: timeout_s must be >= 0"};
  }
  auto in = bus.subscribe<ValidationRequestMsg>(topics::kValidationRequest.name,
                                                topics::kValidationRequest.kind, Delivery::kQueue);
  if (!in) return in.status();
  requests_ = *in;
  auto out = bus.advertise<ValidationResultMsg>(topics::kValidationResult.name,
                                                topics::kValidationResult.kind, name());
  if (!out) return out.status();
  out_ = *out;
  spdlog::info("[{}] validator ({})", name(),
               config_.synchronous ? "synchronous" : "asynchronous worker");
  return Status::ok();
}

Status ValidateStage::start() {
  if (!config_.synchronous && !worker_->running()) {
    Validator* v = validator_.get();
    worker_->setResultWake(&wake());
    worker_->start([v](detail::ValidateJob& job) {
      const ValidationRequestMsg& r = *job.request;
      detail::ValidateResult out = toResult(r, job.taken_ns, runValidate(r, *v));
      job.request.reset();  // release the pooled request on the worker, as soon as possible
      return out;
    });
  }
  return Status::ok();
}

void ValidateStage::stop() {
  if (!waiting_.empty()) {
    spdlog::warn("[{}] stopping with {} validation(s) outstanding", name(), waiting_.size());
  }
  worker_->stop();
}

void ValidateStage::publish(const MsgHeader& header, std::uint64_t request_id,
                            std::uint64_t query_id, const Expected<ValidationResult>& result,
                            std::int64_t taken_ns) {
  Loan<ValidationResultMsg> msg = out_.loan();
  if (!msg) {
    lost("validation result buffers (pool exhausted)", 1);
    return;
  }
  msg->header = header;
  msg->request_id = request_id;
  msg->query_id = query_id;
  msg->ok = result.hasValue();
  if (result) {
    msg->primary_present = result->primary_present;
    msg->constraint_holds = result->constraint_holds;
    msg->reason = result->reason;
  } else {
    ++failed_;
    msg->primary_present = false;
    msg->constraint_holds = false;
    msg->reason = "validation failed: " + result.status().toString();
    spdlog::warn("[{}] request {}: {}", name(), request_id, msg->reason);
  }
  msg->latency_ns = monotonicNowNs() - taken_ns;
  latency_.add(msg->latency_ns);
  spdlog::info("[{}] request {} (query {}): ok={} present={} constraint={} in {:.1f} ms", name(),
               request_id, query_id, msg->ok, msg->primary_present, msg->constraint_holds,
               1e-6 * static_cast<double>(msg->latency_ns));
  ++published_;
  out_.publish(std::move(msg));
}

void ValidateStage::tick(const TickContext&) {
  detail::ValidateResult r;
  while (worker_->poll(r)) {
    auto it = std::find_if(waiting_.begin(), waiting_.end(),
                           [&](const Waiting& w) { return w.request_id == r.request_id; });
    const bool answered = it != waiting_.end() && it->answered;
    if (it != waiting_.end()) waiting_.erase(it);
    if (answered) {
      spdlog::info("[{}] request {}: late result dropped (already answered as timed out)", name(),
                   r.request_id);
      continue;
    }
    if (r.status) {
      publish(r.header, r.request_id, r.query_id, r.result, r.taken_ns);
    } else {
      publish(r.header, r.request_id, r.query_id, r.status, r.taken_ns);
    }
  }
  while (auto m = requests_.take()) {
    const std::int64_t now = monotonicNowNs();
    if (config_.synchronous) {
      publish(m->header, m->request_id, m->query_id, runValidate(*m, *validator_), now);
      continue;
    }
    const MsgHeader header = m->header;
    const std::uint64_t request_id = m->request_id;
    const std::uint64_t query_id = m->query_id;
    if (!worker_->running()) {
      publish(header, request_id, query_id,
              Status(ErrorCode::kUnavailable, "worker not started (start() not called)"), now);
      continue;
    }
    if (!worker_->submit(detail::ValidateJob{std::move(m), now})) {
      publish(header, request_id, query_id,
              Status(ErrorCode::kUnavailable,
                     "busy: " + std::to_string(kMaxPending) + " validations waiting"),
              now);
      continue;
    }
    waiting_.push_back(Waiting{request_id, query_id, header, now, false});
  }
  if (config_.timeout_s > 0.0) {
    const std::int64_t now = monotonicNowNs();
    const auto limit = static_cast<std::int64_t>(config_.timeout_s * 1e9);
    for (Waiting& w : waiting_) {
      if (w.answered || now - w.taken_ns < limit) continue;
      w.answered = true;
      ++timed_out_;
      publish(w.header, w.request_id, w.query_id,
              Status(ErrorCode::kTimeout,
                     "no answer within " + std::to_string(config_.timeout_s) + " s"),
              w.taken_ns);
    }
  }
}

}  // namespace divnav::graph
