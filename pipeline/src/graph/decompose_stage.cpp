#include "divnav/graph/decompose_stage.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "divnav/dataflow/topics.hpp"
#include "divnav/language/lexicon.hpp"
#include "divnav/language/lvlm_decomposer.hpp"
#include "divnav/language/prompt_template.hpp"
#include "io_async_worker.hpp"

namespace divnav::graph {

using namespace dataflow;

namespace detail {

struct DecomposeJob {
  std::uint64_t seq = 0;  ///< Stage-internal: +1 per accepted instruction.
  std::uint64_t query_id = 0;
  std::string text;
  QueryScope scope = QueryScope::kAll;
  bool apply_relations = false;
  MsgHeader header;
  std::int64_t taken_ns = 0;
};

struct DecomposeResult {
  std::uint64_t seq = 0;
  std::uint64_t query_id = 0;
  QueryScope scope = QueryScope::kAll;
  bool apply_relations = false;
  MsgHeader header;
  std::int64_t taken_ns = 0;
  std::int64_t done_ns = 0;
  Status status;
  Decomposition decomposition;
  int dim = 0;
  std::vector<float> embeddings;
  std::vector<std::string> relation_texts;
  std::vector<float> relation_embeddings;
};

class DecomposeWorker
    : public AsyncWorker<DecomposeJob, DecomposeResult, DecomposeStage::kMaxPending> {};

}  // namespace detail

namespace {

/// The related texts of the mapped non-proximity relations that are not in Q, once each.
std::vector<std::string> relationTexts(const Decomposition& d) {
  std::vector<std::string> out;
  for (const RelationConstraint& r : d.relations) {
    if (!r.mapped || r.kind == RelationKind::kProximity) continue;
    for (const std::string& t : r.related) {
      if (std::find(d.query_set.begin(), d.query_set.end(), t) == d.query_set.end() &&
          std::find(out.begin(), out.end(), t) == out.end()) {
        out.push_back(t);
      }
    }
  }
  return out;
}

/// Encodes `texts` into rows of `out` (texts.size() x dim).
Status encodeTexts(TextEncoder& text, const std::vector<std::string>& texts,
                   std::vector<float>& out) {
  const std::size_t dim = static_cast<std::size_t>(text.dim());
  out.assign(texts.size() * dim, 0.0f);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    std::span<float> row(out.data() + i * dim, dim);
    if (Status s = text.encode(texts[i], row); !s) {
      return Status(s.code(), "text encoder: '" + texts[i] + "': " + s.message());
    }
  }
  return Status::ok();
}

/// The whole job: decompose, then embed Q (and, with apply_relations, the relation texts).
/// Runs on the worker (or the tick thread if synchronous). A decomposition that is not
/// understood is a result too (no texts): the mission reports it.
detail::DecomposeResult runDecompose(detail::DecomposeJob& job, Decomposer& decomposer,
                                     TextEncoder& text) {
  detail::DecomposeResult r;
  r.seq = job.seq;
  r.query_id = job.query_id;
  r.scope = job.scope;
  r.apply_relations = job.apply_relations;
  r.header = job.header;
  r.taken_ns = job.taken_ns;
  auto d = decomposer.decompose(job.text);
  if (d && d->understood) applyQueryScope(*d, job.scope);
  if (!d) {
    r.status = d.status();
  } else if (!d->understood) {
    r.decomposition = std::move(*d);
    r.dim = text.dim();
  } else if (d->query_set.empty() || d->query_set.size() > 16) {
    r.status = Status(ErrorCode::kInvalidArgument, "decomposition has " +
                                                       std::to_string(d->query_set.size()) +
                                                       " query texts (1..16 allowed)");
  } else {
    r.decomposition = std::move(*d);
    r.dim = text.dim();
    r.status = encodeTexts(text, r.decomposition.query_set, r.embeddings);
    if (r.status.isOk() && job.apply_relations) {
      r.relation_texts = relationTexts(r.decomposition);
      r.status = encodeTexts(text, r.relation_texts, r.relation_embeddings);
    }
  }
  r.done_ns = monotonicNowNs();
  return r;
}

}  // namespace

Expected<std::unique_ptr<Decomposer>> makeDecomposer(const DecomposeStageConfig& config) {
  auto dir = findLanguageDataDir(config.language_dir);
  if (!dir && config.lexicon_path.empty()) return dir.status();
  const std::string lexicon_path =
      config.lexicon_path.empty() ? *dir + "/lexicon.yaml" : config.lexicon_path;
  auto lexicon = Lexicon::loadFile(lexicon_path);
  if (!lexicon) return lexicon.status();
  RuleDecomposer rules(std::move(*lexicon), config.rules);
  if (config.backend == DecomposeBackend::kRules) {
    return std::unique_ptr<Decomposer>(std::make_unique<RuleDecomposer>(std::move(rules)));
  }
  if (!dir) return dir.status();
  auto prompts = PromptSet::load(*dir, "decompose");
  if (!prompts) return prompts.status();
  return std::unique_ptr<Decomposer>(std::make_unique<LvlmDecomposer>(
      std::make_unique<LvlmClient>(config.lvlm), std::move(rules), std::move(*prompts)));
}

DecomposeStage::DecomposeStage(std::string name, const DecomposeStageConfig& config,
                               std::unique_ptr<Decomposer> decomposer,
                               std::shared_ptr<TextEncoder> text,
                               std::shared_ptr<const void> keep_alive)
    : Stage(std::move(name)),
      config_(config),
      keep_alive_(std::move(keep_alive)),
      text_(std::move(text)),
      decomposer_(std::move(decomposer)),
      worker_(std::make_unique<detail::DecomposeWorker>()) {}

DecomposeStage::~DecomposeStage() { worker_->stop(); }

Expected<std::unique_ptr<DecomposeStage>> DecomposeStage::create(
    std::string name, const DecomposeStageConfig& config, std::shared_ptr<TextEncoder> text,
    std::shared_ptr<const void> keep_alive) {
  auto d = makeDecomposer(config);
  if (!d) return d.status();
  return std::make_unique<DecomposeStage>(std::move(name), config, std::move(*d), std::move(text),
                                          std::move(keep_alive));
}

Status DecomposeStage::connect(Bus& bus) {
  if (!decomposer_ || !text_) {
    return {ErrorCode::kInvalidArgument,
            "decompose stage '" + name() + "': needs a decomposer and a text encoder"};
  }
  auto in = bus.subscribe<InstructionMsg>(topics::kInstruction.name, topics::kInstruction.kind,
                                          Delivery::kQueue);
  if (!in) return in.status();
  instructions_ = *in;
  auto out = bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, name());
  if (!out) return out.status();
  out_ = *out;
  spdlog::info(
      "[{}] decomposer: {} ({}), text embeddings dim {}", name(),
      config_.backend == DecomposeBackend::kRules ? "rule-based" : "LVLM with rules fallback",
      config_.synchronous ? "synchronous" : "asynchronous worker", text_->dim());
  return Status::ok();
}

Status DecomposeStage::start() {
  if (!config_.synchronous && !worker_->running()) {
    Decomposer* d = decomposer_.get();
    TextEncoder* t = text_.get();
    worker_->setResultWake(&wake());
    worker_->start([d, t](detail::DecomposeJob& job) { return runDecompose(job, *d, *t); });
  }
  return Status::ok();
}

void DecomposeStage::stop() {
  if (in_flight_ > 0) {
    spdlog::warn("[{}] stopping with {} instruction(s) not decomposed", name(), in_flight_);
  }
  worker_->stop();
}

void DecomposeStage::tick(const TickContext&) {
  // Finished work first (asynchronous mode), so a result is out one tick earlier.
  detail::DecomposeResult r;
  while (worker_->poll(r)) {
    if (in_flight_ > 0) --in_flight_;
    publishResult(r);
  }
  while (auto m = instructions_.take()) {
    const std::string what = "instruction " + std::to_string(m->query_id);
    if (m->query_id == 0) {
      reject(what, Status(ErrorCode::kInvalidArgument, "query_id 0 is reserved for 'no query'"));
      continue;
    }
    if (m->query_id == last_query_id_ && m->text == last_text_) {
      reject(what, Status(ErrorCode::kInvalidArgument, "duplicate instruction"));
      continue;
    }
    detail::DecomposeJob job{seq_ + 1,           m->query_id, m->text,         m->scope,
                             m->apply_relations, m->header,   monotonicNowNs()};
    if (config_.synchronous) {
      ++seq_;
      last_query_id_ = m->query_id;
      last_text_ = m->text;
      detail::DecomposeResult sr = runDecompose(job, *decomposer_, *text_);
      publishResult(sr);
      continue;
    }
    if (!worker_->running()) {
      reject(what, Status(ErrorCode::kUnavailable, "worker not started (start() not called)"));
      continue;
    }
    if (!worker_->submit(std::move(job))) {
      reject(what, Status(ErrorCode::kUnavailable,
                          "busy: " + std::to_string(kMaxPending) + " instructions waiting"));
      continue;
    }
    ++seq_;
    last_query_id_ = m->query_id;
    last_text_ = m->text;
    ++in_flight_;
  }
}

void DecomposeStage::publishResult(detail::DecomposeResult& r) {
  const std::string what = "instruction " + std::to_string(r.query_id);
  const std::int64_t latency = r.done_ns - r.taken_ns;
  latency_.add(latency);
  if (!r.status) {
    ++failed_;
    reject(what, r.status);
    return;
  }
  if (r.seq != seq_) {
    spdlog::info("[{}] query {} decomposed after query {} arrived: dropped", name(), r.query_id,
                 last_query_id_);
    return;
  }
  Loan<QuerySetMsg> msg = out_.loan();
  if (!msg) {
    lost("query set buffers (pool exhausted)", 1);
    return;
  }
  msg->header = r.header;
  msg->query_id = r.query_id;
  msg->instruction = r.decomposition.instruction;
  msg->texts = r.decomposition.query_set;
  msg->embedding_dim = r.dim;
  msg->embeddings = std::move(r.embeddings);
  msg->relation_texts = std::move(r.relation_texts);
  msg->relation_embeddings = std::move(r.relation_embeddings);
  msg->apply_relations = r.apply_relations;
  msg->decomposition = std::move(r.decomposition);
  if (Status s = msg->validate(); !s) {
    ++failed_;
    reject(what, s);
    return;
  }
  if (!msg->decomposition.understood) {
    spdlog::info("[{}] query {}: not understood: {}", name(), msg->query_id,
                 msg->decomposition.not_understood_reason);
  }
  spdlog::info("[{}] query {}: primary '{}', Q = {} texts ({}, scope {}), {:.1f} ms", name(),
               msg->query_id, msg->decomposition.primary, msg->texts.size(),
               msg->decomposition.source, queryScopeName(r.scope),
               1e-6 * static_cast<double>(latency));
  ++published_;
  out_.publish(std::move(msg));
}

}  // namespace divnav::graph
