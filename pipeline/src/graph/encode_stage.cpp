#include "divnav/graph/encode_stage.hpp"

#include <spdlog/spdlog.h>

#include "divnav/dataflow/topics.hpp"
#include "divnav/models/model_loader.hpp"
#include "divnav/perception/colour_patch_encoder.hpp"

namespace divnav::graph {

using namespace dataflow;

EncodeStage::EncodeStage(std::string name, std::unique_ptr<PatchEncoder> encoder,
                         std::shared_ptr<const void> keep_alive)
    : Stage(std::move(name)), keep_alive_(std::move(keep_alive)), encoder_(std::move(encoder)) {}

Status EncodeStage::connect(Bus& bus) {
  if (!encoder_) return {ErrorCode::kInvalidArgument, "encode stage '" + name() + "': no encoder"};
  auto obs = bus.subscribe<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                           Delivery::kLatest);
  if (!obs) return obs.status();
  observations_ = *obs;
  auto out = bus.advertise<PatchEmbeddingsMsg>(topics::kPatchEmbeddings.name,
                                               topics::kPatchEmbeddings.kind, name(), 16);
  if (!out) return out.status();
  out_ = *out;
  spdlog::info("[{}] patch encoder {}x{} x {}", name(), encoder_->gridRows(), encoder_->gridCols(),
               encoder_->dim());
  return Status::ok();
}

void EncodeStage::tick(const TickContext& ctx) {
  auto o = observations_.take();
  if (!o) return;
  auto what = [&] { return "observation " + std::to_string(o->header.source_seq); };
  if (Status s = o->validate(); !s) {
    reject(what(), s);
    return;
  }
  (void)noteInputAge(o->header, ctx.now_ns, "observation");
  const EncoderInput input{o->rgbView(), o->labelView()};
  if (Status s = encoder_->encode(input, grid_); !s) {
    reject(what(), s);
    return;
  }
  Loan<PatchEmbeddingsMsg> msg = out_.loan();
  if (!msg) {
    lost("patch buffers (pool exhausted)", 1);
    return;
  }
  msg->header = o->header;
  msg->rows = grid_.grid_rows;
  msg->cols = grid_.grid_cols;
  msg->dim = grid_.dim;
  msg->data.assign(grid_.data.begin(), grid_.data.end());
  health().setLastSourceSeq(o->header.source_seq);
  ++frames_;
  out_.publish(std::move(msg));
}

Expected<std::unique_ptr<EncodeStage>> makeImageEncodeStage(ConfigFields& f, std::string name,
                                                            const std::string& backend) {
  if (backend == "model" || backend == "torchscript" || backend == "opencv") {
    auto card = readModelCard(f, backend);
    if (!card) return card.status();
    if (Status s = f.finish(); !s) return s;
    auto encoder = models::loadPatchEncoder(*card);
    if (!encoder) {
      return Status(encoder.status().code(), f.where() + ": " + encoder.status().message());
    }
    return std::make_unique<EncodeStage>(std::move(name), std::move(*encoder));
  }
  if (backend != "colour") {
    return Status(
        ErrorCode::kInvalidArgument,
        f.where() + ": backend '" + backend + "' is not sim, torchscript, opencv, model or colour");
  }
  int rows = 24, cols = 24, dim = 768;
  std::uint64_t seed = 7;
  for (Status s : {f.get("grid_rows", rows), f.get("grid_cols", cols), f.get("dim", dim),
                   f.get("seed", seed), f.finish()}) {
    if (!s) return s;
  }
  if (rows < 1 || cols < 1 || rows > 256 || cols > 256) {
    return Status(ErrorCode::kInvalidArgument,
                  f.where() + ": 'grid_rows' and 'grid_cols' must be in 1..256");
  }
  if (dim < ColourPatchEncoder::kStatistics || dim > 4096) {
    return Status(ErrorCode::kInvalidArgument, f.where() + ": 'dim' must be in " +
                                                   std::to_string(ColourPatchEncoder::kStatistics) +
                                                   "..4096");
  }
  spdlog::info("[{}] STAND-IN colour encoder (not a vision-language model)", name);
  return std::make_unique<EncodeStage>(std::move(name),
                                       std::make_unique<ColourPatchEncoder>(rows, cols, dim, seed));
}

}  // namespace divnav::graph
