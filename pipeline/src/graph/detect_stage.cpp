#include "divnav/graph/detect_stage.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "divnav/dataflow/topics.hpp"
#include "divnav/models/model_loader.hpp"

namespace divnav::graph {

using namespace dataflow;

bool detectionPositionFromDepth(const ObservationMsg& obs, const PixelBox& box, double max_depth_m,
                                int min_pixels, std::vector<float>& scratch, double out_W[3]) {
  const int x0 = std::clamp(box.x_min_px, 0, obs.width_px);
  const int x1 = std::clamp(box.x_max_px, 0, obs.width_px);
  const int y0 = std::clamp(box.y_min_px, 0, obs.height_px);
  const int y1 = std::clamp(box.y_max_px, 0, obs.height_px);
  if (x1 <= x0 || y1 <= y0) return false;
  scratch.clear();
  for (int v = y0; v < y1; ++v) {
    const float* row = obs.depth_m.data() + static_cast<std::size_t>(v) * obs.width_px;
    for (int u = x0; u < x1; ++u) {
      const float d = row[u];
      if (std::isfinite(d) && d > 0.0f && d <= max_depth_m) scratch.push_back(d);
    }
  }
  if (scratch.empty() || static_cast<int>(scratch.size()) < std::max(1, min_pixels)) return false;
  const auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() / 2);
  std::nth_element(scratch.begin(), mid, scratch.end());
  const double d = *mid;
  // Box centre in pixel coordinates (pixel (0,0) has its centre at (0,0)).
  const double u = 0.5 * (x0 + x1 - 1);
  const double v = 0.5 * (y0 + y1 - 1);
  const CameraIntrinsics& K = obs.intrinsics;
  const Eigen::Vector4d p_C((u - K.cx_px) / K.fx_px * d, (v - K.cy_px) / K.fy_px * d, d, 1.0);
  const Eigen::Vector4d p_W = obs.T_W_C * p_C;
  for (int i = 0; i < 3; ++i) out_W[i] = p_W[i];
  return true;
}

DetectStage::DetectStage(std::string name, const DetectStageConfig& config,
                         std::unique_ptr<Detector> detector, std::shared_ptr<const void> keep_alive)
    : Stage(std::move(name)),
      config_(config),
      keep_alive_(std::move(keep_alive)),
      detector_(std::move(detector)) {}

Status DetectStage::connect(Bus& bus) {
  if (!detector_)
    return {ErrorCode::kInvalidArgument, "detect stage '" + name() + "': no detector"};
  auto obs = bus.subscribe<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                           Delivery::kLatest);
  if (!obs) return obs.status();
  observations_ = *obs;
  auto q =
      bus.subscribe<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, Delivery::kQueue);
  if (!q) return q.status();
  queries_ = *q;
  auto out =
      bus.advertise<DetectionsMsg>(topics::kDetections.name, topics::kDetections.kind, name(), 16);
  if (!out) return out.status();
  out_ = *out;
  return Status::ok();
}

void DetectStage::tick(const TickContext& ctx) {
  auto apply = [&](const QuerySetMsg& q) {
    auto what = [&] { return "query set " + std::to_string(q.query_id); };
    if (Status s = q.validate(); !s) {
      reject(what(), s);
    } else if (config_.expected_dim > 0 && q.embedding_dim != config_.expected_dim) {
      reject(what(), Status(ErrorCode::kSizeMismatch,
                            "embedding dim " + std::to_string(q.embedding_dim) + ", expected " +
                                std::to_string(config_.expected_dim)));
    } else {
      query_id_ = q.query_id;
      classes_.clear();
      if (config_.all_query_texts) {
        classes_ = q.texts;
      } else {
        classes_.push_back(q.texts.front());
      }
    }
  };
  inbox_.collect(queries_);
  if (!releasedByInput()) {
    if (const QuerySetMsg* q = inbox_.next(0, false)) apply(*q);
  }
  if (auto fresh = observations_.take()) {
    held_ = std::move(fresh);  // a newer frame replaces one still waiting
    held_since_ns_ = ctx.now_ns;
  }
  if (!held_) return;
  if (releasedByInput()) {
    // The classes of the query in force for the frame, as lockstep detects them (a frame seen
    // under a query whose set has not come yet waits for it, at most max_wait_ms).
    const std::uint64_t epoch = held_->header.query_epoch;
    if (inbox_.waitingFor(epoch)) {
      if (ctx.now_ns - held_since_ns_ < maxWaitNs()) return;
      health().addStale(1);
    }
    if (const QuerySetMsg* q = inbox_.next(epoch, true)) apply(*q);
  }
  if (classes_.empty()) return;
  MessageRef<ObservationMsg> o = std::move(held_);
  auto what = [&] { return "observation " + std::to_string(o->header.source_seq); };
  if (Status s = o->validate(); !s) {
    reject(what(), s);
    return;
  }
  (void)noteInputAge(o->header, ctx.now_ns, "observation");
  detector_->setCameraPosition(o->T_W_C(0, 3), o->T_W_C(1, 3), o->T_W_C(2, 3));
  const EncoderInput input{o->rgbView(), o->labelView()};
  if (Status s = detector_->detect(input, classes_, detections_); !s) {
    reject(what(), s);
    return;
  }
  Loan<DetectionsMsg> msg = out_.loan();
  if (!msg) {
    lost("detection buffers (pool exhausted)", 1);
    return;
  }
  msg->header = o->header;
  msg->query_id = query_id_;
  msg->items.clear();
  for (const Detection& d : detections_) {
    DetectionItem item;
    item.detection = d;
    item.has_position = detectionPositionFromDepth(
        *o, d.box, config_.max_depth_m, config_.min_depth_pixels, depth_scratch_, item.position_W);
    msg->items.push_back(std::move(item));
  }
  health().setLastSourceSeq(o->header.source_seq);
  ++frames_;
  out_.publish(std::move(msg));
}

Expected<std::unique_ptr<DetectStage>> makeModelDetectStage(ConfigFields& f, std::string name,
                                                            const std::string& backend) {
  DetectStageConfig c;
  auto card = readModelCard(f, backend);
  if (!card) return card.status();
  for (Status s : {f.get("expected_dim", c.expected_dim), f.get("max_depth_m", c.max_depth_m),
                   f.get("min_depth_pixels", c.min_depth_pixels),
                   f.get("all_query_texts", c.all_query_texts), f.finish()}) {
    if (!s) return s;
  }
  auto detector = models::loadDetector(*card);
  if (!detector) {
    return Status(detector.status().code(), f.where() + ": " + detector.status().message());
  }
  return std::make_unique<DetectStage>(std::move(name), c, std::move(*detector));
}

}  // namespace divnav::graph
