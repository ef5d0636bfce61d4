#include "divnav/graph/select_stage.hpp"

#include <spdlog/spdlog.h>

#include "divnav/core/rigid_pose.hpp"
#include "divnav/dataflow/topics.hpp"

namespace divnav::graph {

using namespace dataflow;

SelectStage::SelectStage(std::string name, const SelectStageConfig& config)
    : Stage(std::move(name)), config_(config) {}

Status SelectStage::connect(Bus& bus) {
  // A bad config is the caller's error (never replaced by defaults).
  if (Status s = frontiers_.setConfig(config_.frontier); !s) return s;
  if (Status s = clusters_.setConfig(config_.cluster); !s) return s;
  if (Status s = selector_.setConfig(config_.goal); !s) return s;
  if (Status s = bus.subscribe(combined_in_, topics::kCombined, Delivery::kQueue); !s) return s;
  if (Status s = bus.subscribe(layers_in_, topics::kLayers, Delivery::kLatest); !s) return s;
  if (Status s = bus.subscribe(pose_in_, topics::kPose, Delivery::kLatest); !s) return s;
  return bus.advertise(out_, topics::kCandidates, name());
}

void SelectStage::tick(const TickContext& ctx) {
  const GridGeometry& g = config_.map.grid;
  bool got_window = false;
  const std::uint64_t lost_before = combined_in_.dropped();
  while (auto m = combined_in_.take()) {
    if (Status s = m->validate();
        !s || m->layers != 1 || m->grid_size_x != g.size_x || m->grid_size_y != g.size_y) {
      reject("combined-map window", s ? Status(ErrorCode::kSizeMismatch, "another grid") : s);
      continue;
    }
    if (m->query_id != query_id_) {
      if (!m->full) continue;  // wait for the new query's first full map
      query_id_ = m->query_id;
      selector_.reset();
      complete_ = true;
    }
    applyWindow(*m, combined_);
    last_header_ = m->header;
    got_window = true;
  }
  lost("combined-map windows", combined_in_.dropped() - lost_before);
  if (auto l = layers_in_.take()) {
    if (l->layers.size_x != g.size_x || l->layers.size_y != g.size_y ||
        l->layers.navigable.size() != static_cast<std::size_t>(g.cellCount())) {
      reject("exploration layers", Status(ErrorCode::kSizeMismatch, "another grid"));
    } else {
      layers_ = std::move(l);
    }
  }
  if (auto o = pose_in_.take()) {
    if (Status s = o->validate(); !s) {
      reject("robot pose", s);
    } else {
      pose_ = nav::Pose2D{o->T_W_C(0, 3), o->T_W_C(1, 3), opticalAxisYaw(o->T_W_C)};
      pose_seq_ = o->header.source_seq;
    }
  }
  if (got_window && !frame_pending_) {
    frame_pending_ = true;
    pending_since_ns_ = ctx.now_ns;
  }
  if (!complete_ || !layers_ || !pose_) return;
  if (releasedByInput()) {
    // Released by input: one decision per S_comb frame, made once the layers and the pose of
    // that frame (or newer) are here too (at most max_wait_ms, then with what there is).
    if (!frame_pending_) return;
    const std::uint64_t frame = last_header_.source_seq;
    if (layers_->header.source_seq < frame || pose_seq_ < frame) {
      if (ctx.now_ns - pending_since_ns_ < maxWaitNs()) return;
      health().addStale(1);
    }
  }
  frame_pending_ = false;
  (void)noteInputAge(last_header_, ctx.now_ns, "combined map");

  if (Status s = frontiers_.extract(g, layers_->layers, combined_, frontier_out_); !s) {
    reject("frontier extraction input", s);
    return;
  }
  if (Status s = clusters_.extract(g, layers_->layers, combined_, cluster_out_); !s) {
    reject("cluster extraction input", s);
    return;
  }
  if (spdlog::should_log(spdlog::level::debug)) {
    double sum = 0.0;
    for (float v : combined_) sum += v;
    std::size_t nav = 0;
    for (std::uint8_t v : layers_->layers.navigable) nav += v;
    spdlog::debug(
        "{}: frame {} layers {} pose frame {} S_comb sum {:.6f} navigable {} frontiers {} "
        "clusters {}",
        name(), last_header_.source_seq, layers_->header.source_seq, pose_seq_, sum, nav,
        frontier_out_.size(), cluster_out_.size());
  }
  all_.clear();
  all_.insert(all_.end(), frontier_out_.begin(), frontier_out_.end());
  all_.insert(all_.end(), cluster_out_.begin(), cluster_out_.end());
  auto decision = selector_.select(all_, *pose_);
  Loan<CandidatesMsg> msg = out_.loan();
  if (!msg) return;
  msg->header = last_header_;
  msg->query_id = query_id_;
  msg->items = all_;
  msg->chosen_index = -1;
  if (decision && decision->goal) {
    for (std::size_t i = 0; i < all_.size(); ++i) {
      if (all_[i].x_m == decision->goal->x_m && all_[i].y_m == decision->goal->y_m &&
          all_[i].source == decision->goal->source) {
        msg->chosen_index = static_cast<int>(i);
        break;
      }
    }
  }
  health().setLastSourceSeq(last_header_.source_seq);
  out_.publish(std::move(msg));
}

}  // namespace divnav::graph
