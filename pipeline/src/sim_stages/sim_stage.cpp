// SIMULATION ONLY: the simulator stage (see sim_stage.hpp).
#include "divnav/sim_stages/sim_stage.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <utility>

#include "divnav/dataflow/topics.hpp"

namespace divnav::graph {

using namespace dataflow;

Expected<std::shared_ptr<const sim::Scene>> loadSimScene(const SimSceneSource& source) {
  if (!source.scene_path.empty()) {
    auto scene = sim::loadScene(source.scene_path);
    if (!scene) return scene.status();
    return std::shared_ptr<const sim::Scene>(std::make_shared<sim::Scene>(std::move(*scene)));
  }
  auto scene = sim::generateScene(source.seed, source.generator);
  if (!scene) return scene.status();
  return std::shared_ptr<const sim::Scene>(std::make_shared<sim::Scene>(std::move(*scene)));
}

Status SimStageConfig::validate() const {
  if (Status s = agent.validate(); !s) return s;
  if (Status s = renderer.validate(); !s) return s;
  if (actions_per_tick < 1) {
    return {ErrorCode::kInvalidArgument, "sim stage: actions_per_tick must be >= 1"};
  }
  if (episode_index < 0) {
    return {ErrorCode::kInvalidArgument, "sim stage: episode_index must be >= 0"};
  }
  if (!(action_timeout_ms >= 0.0)) {
    return {ErrorCode::kInvalidArgument, "sim stage: action_timeout_ms must be >= 0"};
  }
  return Status::ok();
}

Expected<sim::AgentPose> findFreeStart(const sim::Scene& scene, const sim::AgentConfig& agent) {
  const sim::ObstacleMap obstacles(scene, agent);
  for (int pass = 0; pass < 2; ++pass) {
    for (const sim::Room& room : scene.rooms) {
      if (pass == 0 && room.type == sim::RoomType::kHallway) continue;
      const double cx = 0.5 * (room.x_min_m + room.x_max_m);
      const double cy = 0.5 * (room.y_min_m + room.y_max_m);
      // Rings of growing radius around the centre, 5 cm grid: the closest free spot.
      for (int r = 0; r < 100; ++r) {
        for (int i = -r; i <= r; ++i) {
          for (int j = -r; j <= r; ++j) {
            if (std::max(std::abs(i), std::abs(j)) != r) continue;
            const double x = cx + 0.05 * i;
            const double y = cy + 0.05 * j;
            if (!room.contains(x, y)) continue;
            if (obstacles.discFree(x, y, agent.radius_m)) return sim::AgentPose{x, y, 0.0};
          }
        }
      }
    }
  }
  return Status(ErrorCode::kUnavailable, "sim stage: no free start pose in any room");
}

Expected<std::unique_ptr<SimStage>> SimStage::create(std::string name,
                                                     const SimStageConfig& config) {
  auto scene = loadSimScene(config.scene);
  if (!scene) return scene.status();
  return create(std::move(name), config, std::move(*scene));
}

Expected<std::unique_ptr<SimStage>> SimStage::create(std::string name, const SimStageConfig& config,
                                                     std::shared_ptr<const sim::Scene> scene) {
  if (!scene) return Status(ErrorCode::kInvalidArgument, "sim stage: no scene");
  if (Status s = config.validate(); !s) return s;
  if (Status s = scene->validate(); !s) return s;
  auto renderer = sim::Renderer::create(*scene, config.renderer);
  if (!renderer) return renderer.status();
  std::unique_ptr<SimStage> stage(
      new SimStage(std::move(name), config, std::move(scene), std::move(*renderer)));
  if (Status s = stage->initialEpisode(); !s) return s;
  return stage;
}

SimStage::SimStage(std::string name, const SimStageConfig& config,
                   std::shared_ptr<const sim::Scene> scene, sim::Renderer renderer)
    : Stage(std::move(name)),
      config_(config),
      scene_(std::move(scene)),
      agent_(*scene_, config.agent),
      renderer_(std::move(renderer)) {}

Status SimStage::initialEpisode() {
  std::optional<sim::Episode> episode;
  if (!config_.episodes_path.empty()) {
    auto episodes = sim::loadEpisodes(config_.episodes_path);
    if (!episodes) return episodes.status();
    if (static_cast<std::size_t>(config_.episode_index) >= episodes->size()) {
      return {ErrorCode::kOutOfRange, "sim stage: episode_index " +
                                          std::to_string(config_.episode_index) + " but '" +
                                          config_.episodes_path + "' has " +
                                          std::to_string(episodes->size()) + " episodes"};
    }
    episode = (*episodes)[static_cast<std::size_t>(config_.episode_index)];
  } else if (config_.generate_episode) {
    sim::EpisodeConfig ec = config_.episodes;
    ec.agent = config_.agent;
    ec.count = config_.episode_index + 1;
    auto episodes = sim::generateEpisodes(*scene_, ec);
    if (!episodes) return episodes.status();
    if (static_cast<std::size_t>(config_.episode_index) >= episodes->size()) {
      return {ErrorCode::kUnavailable, "sim stage: the scene gave too few episodes"};
    }
    episode = (*episodes)[static_cast<std::size_t>(config_.episode_index)];
  }
  sim::AgentPose start;
  if (config_.start_pose) {
    start = *config_.start_pose;
  } else if (episode) {
    start = episode->start;
  } else {
    auto free = findFreeStart(*scene_, config_.agent);
    if (!free) return free.status();
    start = *free;
  }
  if (Status s = agent_.reset(start); !s) {
    return {s.code(), "sim stage: start pose: " + s.message()};
  }
  start_ = start;
  episode_ = std::move(episode);
  path_length_m_ = 0.0;
  return Status::ok();
}

Status SimStage::connect(Bus& bus) {
  const bool latest = config_.latest_action_only || config_.step_on_action;
  auto actions = bus.subscribe<ActionMsg>(topics::kAction.name, topics::kAction.kind,
                                          latest ? Delivery::kLatest : Delivery::kQueue);
  if (!actions) return actions.status();
  actions_ = *actions;
  auto obs = bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                           name(), 16);
  if (!obs) return obs.status();
  observations_ = *obs;
  if (Status s = bus.advertise(poses_, topics::kPose, name()); !s) return s;
  if (config_.publish_ground_truth) {
    auto gt = bus.advertise<GroundTruthMsg>(topics::kGroundTruth.name, topics::kGroundTruth.kind,
                                            name(), 16);
    if (!gt) return gt.status();
    ground_truth_ = *gt;
  }
  spdlog::info(
      "[{}] SIMULATION: scene seed {} ({} rooms, {} instances), camera {}x{} {:.0f} deg, "
      "episode {}",
      name(), scene_->seed, scene_->rooms.size(), scene_->instances.size(),
      config_.renderer.camera.width_px, config_.renderer.camera.height_px,
      config_.renderer.camera.hfov_deg, episode_ ? std::to_string(episode_->id) : "none");
  return Status::ok();
}

Status SimStage::setEpisode(const sim::Episode& episode, std::optional<sim::AgentPose> start_pose) {
  for (const auto& t : episode.targets) {
    if (scene_->findInstance(t.instance_id) == nullptr) {
      return {ErrorCode::kInvalidArgument, "sim stage: episode target instance " +
                                               std::to_string(t.instance_id) +
                                               " is not in the scene"};
    }
  }
  const sim::AgentPose pose = start_pose ? *start_pose : episode.start;
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.yaw_rad) ||
      !agent_.isFree(pose.x_m, pose.y_m)) {
    return {ErrorCode::kInvalidArgument, "sim stage: episode start pose is not free"};
  }
  std::lock_guard<std::mutex> lock(pending_mutex_);
  pending_ = Pending{episode, true, pose};
  return Status::ok();
}

Status SimStage::resetAgent(std::optional<sim::AgentPose> pose) {
  std::lock_guard<std::mutex> lock(pending_mutex_);
  sim::AgentPose p = start_;
  if (pose) {
    p = *pose;
  } else if (pending_ && pending_->episode) {
    p = pending_->pose;
  }
  if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad) ||
      !agent_.isFree(p.x_m, p.y_m)) {
    return {ErrorCode::kInvalidArgument, "sim stage: reset pose is not free"};
  }
  if (!pending_) pending_ = Pending{};
  pending_->reset = true;
  pending_->pose = p;
  return Status::ok();
}

void SimStage::applyPending() {
  std::optional<Pending> p;
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    p = std::exchange(pending_, std::nullopt);
  }
  if (!p) return;
  if (p->episode) {
    episode_ = std::move(p->episode);
    query_epoch_ = 0;  // a new episode: its mission starts its queries anew
  }
  if (p->reset) {
    if (Status s = agent_.reset(p->pose); !s) {
      reject("agent reset", s);
      return;
    }
    {
      // resetAgent() reads start_ from other threads under the same lock.
      std::lock_guard<std::mutex> lock(pending_mutex_);
      start_ = p->pose;
    }
    path_length_m_ = 0.0;
    // Commands issued before the reset belong to the old episode.
    std::uint64_t discarded = 0;
    while (auto a = actions_.take()) ++discarded;
    const auto level = p->episode ? spdlog::level::info : spdlog::level::debug;
    spdlog::log(level, "[{}] SIMULATION: agent reset to ({:.2f}, {:.2f}, {:.1f} deg){}{}", name(),
                p->pose.x_m, p->pose.y_m, p->pose.yaw_rad * 57.29577951308232,
                episode_ ? ", episode " + std::to_string(episode_->id) : std::string(),
                discarded > 0 ? ", " + std::to_string(discarded) + " queued actions dropped"
                              : std::string());
  }
}

void SimStage::applyAction(const ActionMsg& a) {
  const std::string what = "action " + std::to_string(a.action_id);
  sim::StepOutcome outcome;
  switch (a.kind) {
    case ActionKind::kStop:
      break;
    case ActionKind::kMoveForward:
      outcome = agent_.act(sim::DiscreteAction::kMoveForward);
      break;
    case ActionKind::kTurnLeft:
      outcome = agent_.act(sim::DiscreteAction::kTurnLeft);
      break;
    case ActionKind::kTurnRight:
      outcome = agent_.act(sim::DiscreteAction::kTurnRight);
      break;
    case ActionKind::kVelocity: {
      auto r = agent_.applyVelocity(a.linear_mps, a.angular_radps, a.duration_s);
      if (!r) {
        ++rejected_actions_;
        reject(what, r.status());
        return;
      }
      outcome = *r;
      break;
    }
    default:
      ++rejected_actions_;
      reject(what, Status(ErrorCode::kInvalidArgument,
                          "unknown action kind " + std::to_string(static_cast<int>(a.kind))));
      return;
  }
  ++actions_applied_;
  last_action_id_ = a.action_id;
  if (a.header.query_epoch > query_epoch_) {
    query_epoch_ = a.header.query_epoch;
    search_epoch_ = a.header.search_epoch;
  } else if (a.header.query_epoch == query_epoch_) {
    search_epoch_ = std::max(search_epoch_, a.header.search_epoch);
  }
  path_length_m_ += outcome.moved_m;
  if (outcome.collided) ++collisions_;
}

void SimStage::tick(const TickContext& ctx) {
  applyPending();
  if (config_.step_on_action && frame_ > 0) {
    // The action answering the current frame (older ones are superseded: skip them).
    auto a = actions_.take();
    while (a && a->header.source_seq != frame_) a = actions_.take();
    if (a) {
      applyAction(*a);  // (its age is the frame period by construction: not recorded)
    } else {
      const std::int64_t timeout_ns =
          config_.action_timeout_ms > 0.0
              ? static_cast<std::int64_t>(config_.action_timeout_ms * 1e6)
              : maxWaitNs();
      if (ctx.now_ns - last_frame_ns_ < timeout_ns) return;  // not yet: wait for the action
      ++late_steps_;
      health().addStale(1);
      if (late_steps_ <= 5 || late_steps_ % 100 == 0) {
        spdlog::warn(
            "[{}] SIMULATION: no action for frame {} within {:.0f} ms: next frame with "
            "the agent unmoved (#{})",
            name(), frame_, timeout_ns * 1e-6, late_steps_);
      }
    }
    publish(ctx);
    last_frame_ns_ = ctx.now_ns;
    return;
  }
  for (int i = 0; i < config_.actions_per_tick; ++i) {
    auto a = actions_.take();
    if (!a) break;
    applyAction(*a);
  }
  if (const std::uint64_t d = actions_.dropped();
      !config_.latest_action_only && d > lost_actions_seen_) {  // superseded is not lost
    lost("actions", d - lost_actions_seen_);
    lost_actions_seen_ = d;
  }
  publish(ctx);
  last_frame_ns_ = ctx.now_ns;
}

void SimStage::publish(const TickContext& ctx) {
  const Eigen::Matrix4d T_W_C = agent_.T_W_C();
  if (Status s = renderer_.render(T_W_C, frame_scratch_); !s) {
    reject("render", s);
    return;
  }
  Loan<ObservationMsg> obs = observations_.loan();
  if (!obs) {
    lost("observation buffers (pool exhausted)", 1);
    return;
  }
  ++frame_;
  MsgHeader header;
  header.source_seq = frame_;
  header.source_stamp_ns = ctx.now_ns;
  header.query_epoch = std::max(query_epoch_, config_.first_query_epoch);
  header.search_epoch = header.query_epoch == query_epoch_ ? search_epoch_ : 0;
  obs->header = header;
  obs->frame_id = "sim_camera";
  obs->width_px = frame_scratch_.width_px;
  obs->height_px = frame_scratch_.height_px;
  obs->rgb.assign(frame_scratch_.rgb.begin(), frame_scratch_.rgb.end());
  obs->depth_m.assign(frame_scratch_.depth_m.begin(), frame_scratch_.depth_m.end());
  obs->labels.assign(frame_scratch_.instance_id.begin(), frame_scratch_.instance_id.end());
  obs->intrinsics = frame_scratch_.intrinsics;
  obs->T_W_C = T_W_C;
  observations_.publish(std::move(obs));
  if (Loan<PoseMsg> pose = poses_.loan()) {
    pose->header = header;
    pose->T_W_C = T_W_C;
    poses_.publish(std::move(pose));
  } else {
    lost("pose (pool exhausted)", 1);
  }
  health().setLastSourceSeq(frame_);

  if (!ground_truth_) return;
  Loan<GroundTruthMsg> gt = ground_truth_.loan();
  if (!gt) {
    lost("ground-truth buffers (pool exhausted)", 1);
    return;
  }
  gt->header = header;
  gt->episode_id = episode_ ? static_cast<std::uint64_t>(episode_->id) : 0;
  gt->agent_x_m = agent_.pose().x_m;
  gt->agent_y_m = agent_.pose().y_m;
  gt->agent_yaw_rad = agent_.pose().yaw_rad;
  gt->path_length_m = path_length_m_;
  gt->targets.clear();
  if (episode_) {
    for (const sim::EpisodeTarget& t : episode_->targets) {
      GroundTruthTarget g;
      g.instruction = t.instruction;
      g.kind = sim::instructionKindName(t.kind);
      g.instance_id = t.instance_id;
      if (const sim::Instance* inst = scene_->findInstance(t.instance_id)) {
        const Eigen::Vector3d c = inst->bounds.centre();
        g.position_W[0] = c.x();
        g.position_W[1] = c.y();
        g.position_W[2] = c.z();
      }
      gt->targets.push_back(std::move(g));
    }
  }
  ground_truth_.publish(std::move(gt));
}

}  // namespace divnav::graph
