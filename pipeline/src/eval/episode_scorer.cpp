#include "divnav/eval/episode_scorer.hpp"

#include <algorithm>

#include "divnav/eval/episode_runner.hpp"
#include "divnav/sim/vocabulary.hpp"

namespace divnav::eval {

using dataflow::MissionStatusMsg;
using nav::MissionState;

EpisodeScorer::EpisodeScorer(const sim::Scene& scene, const sim::Episode& episode,
                             const EpisodeRunConfig& config, const sim::AgentConfig& agent,
                             EpisodeTrace* trace, TargetEnded on_end)
    : scene_(scene),
      episode_(episode),
      config_(config),
      trace_(trace),
      on_end_(std::move(on_end)),
      field_(scene, agent, 0.1),
      result_(newEpisodeResult(scene, episode, config.method)),
      running_(episode.targets.size()) {
  if (trace_ != nullptr) {
    trace_->targets.assign(episode.targets.size(), {});
    for (std::size_t i = 0; i < episode.targets.size(); ++i) {
      trace_->targets[i].instruction = episode.targets[i].instruction;
    }
  }
}

void EpisodeScorer::onGroundTruth(dataflow::MessageRef<dataflow::GroundTruthMsg> gt) {
  if (!gt) return;
  gt_ = std::move(gt);
  if (trace_ != nullptr && gt_->header.seq != last_gt_seq_) {
    last_gt_seq_ = gt_->header.seq;
    trace_->trajectory.push_back({gt_->agent_x_m, gt_->agent_y_m, gt_->agent_yaw_rad});
  }
}

void EpisodeScorer::onObservation(dataflow::MessageRef<dataflow::ObservationMsg> obs) {
  if (obs) obs_ = std::move(obs);
}

void EpisodeScorer::onQuerySet(const dataflow::QuerySetMsg& query_set) {
  queries_[query_set.query_id] = {query_set.texts, query_set.decomposition.primary};
}

bool EpisodeScorer::allEnded() const noexcept {
  return std::all_of(result_.targets.begin(), result_.targets.end(),
                     [](const TargetResult& t) { return !t.termination.empty(); });
}

void EpisodeScorer::onStatus(const MissionStatusMsg& st) {
  const int idx = st.target_index;
  if (idx < 0 || idx >= static_cast<int>(running_.size())) return;
  Running& run = running_[static_cast<std::size_t>(idx)];
  if (st.state != MissionState::kComplete) run.query_id = st.query_id;
  run.last_step = std::max(run.last_step, static_cast<int>(st.step));
  run.validations = st.validations;
  run.rejections = st.rejections;
  run.approach_timeouts = st.approach_timeouts;
  run.checked_resets = st.checked_resets;
  if (idx != current_ && st.state != MissionState::kComplete) {
    // The previous target's end was not seen (over DDS a status sample can be overwritten):
    // the mission's FOUND count says how it ended.
    if (current_ >= 0 && result_.targets[static_cast<std::size_t>(current_)].termination.empty()) {
      const auto found_seen =
          std::count_if(result_.targets.begin(), result_.targets.end(),
                        [](const TargetResult& t) { return t.termination == "found"; });
      if (st.found > found_seen) {
        markFound(current_);
      } else {
        finish(current_, TargetOutcome::kNotFound, "terminated_not_found");
      }
    }
    startTarget(idx, st);
  }
  TargetResult& r = result_.targets[static_cast<std::size_t>(idx)];
  if (!r.termination.empty()) return;
  if (st.state == MissionState::kFound) {
    markFound(idx);
  } else if (st.state == MissionState::kTerminatedNotFound) {
    // An unsatisfiable instruction (simulator, issue 17) is answered right only by saying so.
    const bool right_no = st.termination == nav::TerminationReason::kConstraintNotSatisfied &&
                          !episode_.targets[static_cast<std::size_t>(idx)].satisfiable;
    r.termination_detail = st.termination_detail;
    finish(idx, right_no ? TargetOutcome::kSuccess : TargetOutcome::kNotFound,
           st.termination == nav::TerminationReason::kNone
               ? std::string("terminated_not_found")
               : std::string(nav::terminationReasonName(st.termination)));
  }
  if (!r.termination.empty() && end_frame_ == 0 && (allEnded() || stopped_)) {
    end_frame_ = st.header.source_seq;
  }
}

void EpisodeScorer::startTarget(int index, const MissionStatusMsg& st) {
  current_ = index;
  Running& run = running_[static_cast<std::size_t>(index)];
  run.start_path_m = gt_ ? gt_->path_length_m : 0.0;
  run.validations_at_start = st.validations;
  run.rejections_at_start = st.rejections;
  if (gt_) {
    result_.targets[static_cast<std::size_t>(index)].shortest_m = field_.shortestToInstance(
        gt_->agent_x_m, gt_->agent_y_m,
        episode_.targets[static_cast<std::size_t>(index)].instance_id, config_.success_radius_m);
  }
}

void EpisodeScorer::markFound(int index) {
  const sim::EpisodeTarget& target = episode_.targets[static_cast<std::size_t>(index)];
  const double d = gt_ ? GeodesicField::footprintDistance(scene_, target.instance_id,
                                                          gt_->agent_x_m, gt_->agent_y_m)
                       : -1.0;
  result_.targets[static_cast<std::size_t>(index)].found_distance_m = d;
  // FOUND for an instruction that no instance meets is wrong wherever it is.
  const bool ok = target.satisfiable && d >= 0.0 && d <= config_.success_radius_m;
  if (trace_ != nullptr) {
    EpisodeTrace::Target& t = trace_->targets[static_cast<std::size_t>(index)];
    t.found = true;
    if (obs_) {
      t.frame_width = obs_->width_px;
      t.frame_height = obs_->height_px;
      t.found_rgb = obs_->rgb;
    }
    if (gt_) t.found_pose = {gt_->agent_x_m, gt_->agent_y_m, gt_->agent_yaw_rad};
  }
  finish(index, ok ? TargetOutcome::kSuccess : TargetOutcome::kFalsePositive, "found");
}

void EpisodeScorer::finish(int index, TargetOutcome outcome, const std::string& why) {
  const Running& run = running_[static_cast<std::size_t>(index)];
  TargetResult& r = result_.targets[static_cast<std::size_t>(index)];
  r.outcome = outcome;
  r.termination = why;
  r.steps = run.last_step;
  r.path_length_m = gt_ ? gt_->path_length_m - run.start_path_m : 0.0;
  r.validations = static_cast<int>(run.validations - run.validations_at_start);
  r.rejections = static_cast<int>(run.rejections - run.rejections_at_start);
  r.approach_timeouts = static_cast<int>(run.approach_timeouts);
  r.checked_resets = static_cast<int>(run.checked_resets);
  const auto q = queries_.find(run.query_id);
  const QueryInfo none;
  const QueryInfo& info = q != queries_.end() ? q->second : none;
  r.query_set = info.texts;
  // Did the decomposition name the target? (the simulator's vocabulary: ground truth side)
  r.primary_ok = sim::detectorCategory(info.primary) ==
                 episode_.targets[static_cast<std::size_t>(index)].category;
  if (on_end_) on_end_(index, run.query_id, r);
  if (config_.protocol == Protocol::kMultiOn && outcome != TargetOutcome::kSuccess) {
    stopped_ = true;
  }
}

void EpisodeScorer::endRunning(const std::string& why, int steps) {
  if (current_ < 0) return;
  TargetResult& r = result_.targets[static_cast<std::size_t>(current_)];
  if (!r.termination.empty()) return;
  if (steps >= 0) running_[static_cast<std::size_t>(current_)].last_step = steps;
  finish(current_, TargetOutcome::kNotFound, why);
}

}  // namespace divnav::eval
