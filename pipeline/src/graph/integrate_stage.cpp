#include "divnav/graph/integrate_stage.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "divnav/dataflow/topics.hpp"

namespace divnav::graph {

using namespace dataflow;

IntegrateStage::IntegrateStage(std::string name, const IntegrateStageConfig& config)
    : Stage(std::move(name)),
      config_(config),
      integrator_(config.map.grid, config.map.feature_dim, config.integration) {}

Status IntegrateStage::connect(Bus& bus) {
  if (Status s = bus.subscribe(observations_, topics::kObservation, Delivery::kLatest); !s)
    return s;
  if (Status s = bus.subscribe(patches_, topics::kPatchEmbeddings, Delivery::kLatest); !s) return s;
  return bus.advertise(out_, topics::kCellMeasurements, name());
}

Status IntegrateStage::checkJump(const Eigen::Vector3d& p, std::int64_t stamp_ns) {
  if (config_.max_pose_jump_m <= 0.0 || !have_position_) return Status::ok();
  auto allowed = [&](std::int64_t from_ns) {
    const double gap_s = std::abs(static_cast<double>(stamp_ns - from_ns)) * 1e-9;
    return config_.max_pose_jump_m + config_.max_speed_mps * gap_s;
  };
  const double jump = (p - last_position_).norm();
  if (jump <= allowed(last_stamp_ns_)) {
    jumped_run_ = 0;
    return Status::ok();
  }
  // A run of jumped frames that agree with each other: the robot is really there.
  const bool continues =
      jumped_run_ > 0 && (p - jumped_position_).norm() <= allowed(jumped_stamp_ns_);
  jumped_run_ = continues ? jumped_run_ + 1 : 1;
  jumped_position_ = p;
  jumped_stamp_ns_ = stamp_ns;
  if (config_.relocalise_after > 0 && jumped_run_ >= config_.relocalise_after) {
    spdlog::warn("[{}] relocalised: {} frames in a row {:.2f} m from the last integrated one",
                 name(), jumped_run_, jump);
    jumped_run_ = 0;
    return Status::ok();
  }
  return Status(ErrorCode::kBadPose, "camera jumped " + std::to_string(jump) +
                                         " m since the last integrated frame (allowed " +
                                         std::to_string(allowed(last_stamp_ns_)) + " m)");
}

namespace {

constexpr const char* kNoSlot = "its partner did not come while newer halves filled every slot";

std::string tooOld(std::uint64_t newest) {
  return "its partner did not come; frame " + std::to_string(newest) + " is integrated already";
}

}  // namespace

template <typename Msg>
void IntegrateStage::hold(MessageRef<Msg> half, std::array<MessageRef<Msg>, kPairSlots>& held,
                          const char* what) {
  const std::uint64_t seq = half->header.source_seq;
  if (tooOldToPair(seq) && half->header.source_stamp_ns != 0 && last_stamp_ns_ != 0 &&
      half->header.source_stamp_ns > last_stamp_ns_) {
    // Far behind in number but newer in time: the source restarted its numbering (a restarted
    // ingest process counts from 1 again). What is held belongs to the old numbering.
    spdlog::warn("[{}] {} {} is newer than frame {}: the source restarted its numbering", name(),
                 what, seq, newest_integrated_seq_);
    for (MessageRef<ObservationMsg>& h : held_observations_) h.reset();
    for (MessageRef<PatchEmbeddingsMsg>& h : held_patches_) h.reset();
    newest_integrated_seq_ = 0;
  }
  if (tooOldToPair(seq)) {
    gaveUp(std::string(what) + " " + std::to_string(seq), tooOld(newest_integrated_seq_));
    return;
  }
  MessageRef<Msg>* slot = nullptr;
  for (MessageRef<Msg>& h : held) {
    if (h && h->header.source_seq == seq) {  // a copy of one held: the newer copy
      slot = &h;
      break;
    }
    if (!h && slot == nullptr) slot = &h;
  }
  if (slot == nullptr) {  // every slot taken: the oldest half gives way
    slot = &held.front();
    for (MessageRef<Msg>& h : held) {
      if (h->header.source_seq < (*slot)->header.source_seq) slot = &h;
    }
    if ((*slot)->header.source_seq > seq) {
      gaveUp(std::string(what) + " " + std::to_string(seq), kNoSlot);
      return;
    }
    gaveUp(std::string(what) + " " + std::to_string((*slot)->header.source_seq), kNoSlot);
  }
  *slot = std::move(half);
}

template <typename Msg>
void IntegrateStage::dropTooOld(std::array<MessageRef<Msg>, kPairSlots>& held, const char* what) {
  for (MessageRef<Msg>& h : held) {
    if (h && tooOldToPair(h->header.source_seq)) {
      gaveUp(std::string(what) + " " + std::to_string(h->header.source_seq),
             tooOld(newest_integrated_seq_));
      h.reset();
    }
  }
}

void IntegrateStage::tick(const TickContext& ctx) {
  if (auto o = observations_.take()) {
    if (Status s = o->validate(); !s) {
      reject("observation " + std::to_string(o->header.source_seq), s);
    } else {
      hold(std::move(o), held_observations_, "observation");
    }
  }
  if (auto p = patches_.take()) {
    if (Status s = p->validate(); !s) {
      reject("patch embeddings " + std::to_string(p->header.source_seq), s);
    } else if (p->dim != config_.map.feature_dim) {
      reject(
          "patch embeddings " + std::to_string(p->header.source_seq),
          Status(ErrorCode::kSizeMismatch, "dim " + std::to_string(p->dim) + " but the map has " +
                                               std::to_string(config_.map.feature_dim)));
    } else {
      hold(std::move(p), held_patches_, "patch embeddings");
    }
  }
  // Every complete pair, oldest first: two frames that came out of order leave in order.
  for (;;) {
    MessageRef<ObservationMsg>* obs = nullptr;
    MessageRef<PatchEmbeddingsMsg>* patches = nullptr;
    for (MessageRef<ObservationMsg>& o : held_observations_) {
      if (!o || (obs != nullptr && (*obs)->header.source_seq < o->header.source_seq)) continue;
      for (MessageRef<PatchEmbeddingsMsg>& p : held_patches_) {
        if (p && p->header.source_seq == o->header.source_seq) {
          obs = &o;
          patches = &p;
        }
      }
    }
    if (obs == nullptr) break;
    integratePair(**obs, **patches, ctx);
    newest_integrated_seq_ = std::max(newest_integrated_seq_, (*obs)->header.source_seq);
    obs->reset();
    patches->reset();
  }
  dropTooOld(held_observations_, "observation");
  dropTooOld(held_patches_, "patch embeddings");
}

void IntegrateStage::integratePair(const ObservationMsg& obs, const PatchEmbeddingsMsg& patches,
                                   const TickContext& ctx) {
  const std::uint64_t so = obs.header.source_seq;
  (void)noteInputAge(obs.header, ctx.now_ns, "observation");
  FrameInput frame{obs.depthView(), obs.intrinsics, obs.T_W_C, patches.view()};
  const Eigen::Vector3d position = obs.T_W_C.block<3, 1>(0, 3);
  if (Status s = checkJump(position, obs.header.source_stamp_ns); !s) {
    reject("frame " + std::to_string(so), s);
    return;
  }
  Loan<CellMeasurementsMsg> msg = out_.loan();
  if (!msg) {
    lost("measurement buffers (pool exhausted)", 1);
  } else if (Status s = integrator_.integrate(frame, msg->cells); !s) {
    reject("frame " + std::to_string(so), s);
  } else {
    msg->header = obs.header;
    msg->grid_size_x = config_.map.grid.size_x;
    msg->grid_size_y = config_.map.grid.size_y;
    msg->cell_size_m = config_.map.grid.cell_size_m;
    health().setLastSourceSeq(std::max(so, newest_integrated_seq_));  // a late frame: not back
    ++frames_;
    have_position_ = true;
    last_position_ = position;
    last_stamp_ns_ = obs.header.source_stamp_ns;
    out_.publish(std::move(msg));
  }
}

}  // namespace divnav::graph
