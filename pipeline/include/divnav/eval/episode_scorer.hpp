#pragma once
/// @file episode_scorer.hpp
/// SIMULATION ONLY. Scores one episode from what the mission reports and what the simulator
/// knows: the one scoring of both runners (eval::runEpisode in lockstep, and the run over DDS of
/// `divnav demo` / `divnav eval --transport dds`), so both give the same result for the same
/// reports. Fed with every mission status in order, the latest ground truth and observation, and
/// every query set; a target ends when its status says FOUND (success if the agent is within
/// the success radius of the target's footprint, else a false positive) or terminated_not_found
/// (TNF, with the mission's reason).

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "divnav/dataflow/ground_truth_msg.hpp"
#include "divnav/dataflow/message_pool.hpp"
#include "divnav/dataflow/mission_status_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/eval/geodesic.hpp"
#include "divnav/eval/metrics.hpp"
#include "divnav/sim/agent.hpp"
#include "divnav/sim/episode.hpp"
#include "divnav/sim/scene.hpp"

namespace divnav::eval {

struct EpisodeRunConfig;
struct EpisodeTrace;

class EpisodeScorer {
 public:
  /// Called when target `index` ends, with the query it was searched under and its result (the
  /// runner copies its S_i / S_comb into the trace).
  using TargetEnded =
      std::function<void(int index, std::uint64_t query_id, const TargetResult& result)>;

  /// `scene`, `episode`, `config` and `trace` (optional: the trajectory and the FOUND frames)
  /// must outlive the scorer. `agent`: the simulated agent (its radius for the geodesic field).
  EpisodeScorer(const sim::Scene& scene, const sim::Episode& episode,
                const EpisodeRunConfig& config, const sim::AgentConfig& agent, EpisodeTrace* trace,
                TargetEnded on_end = {});

  /// The latest ground truth; a new sequence number adds a trajectory point to the trace.
  void onGroundTruth(dataflow::MessageRef<dataflow::GroundTruthMsg> gt);
  /// The latest observation (the trace's camera frame at FOUND).
  void onObservation(dataflow::MessageRef<dataflow::ObservationMsg> obs);
  /// A query set: Q and the decomposition's primary of its query.
  void onQuerySet(const dataflow::QuerySetMsg& query_set);
  /// One mission status, in publication order.
  void onStatus(const dataflow::MissionStatusMsg& status);
  /// Ends the target still running (the run stopped before its status said so): not found,
  /// termination `why` ("episode_cap", "interrupted"), `steps` agent steps (< 0: the last
  /// step its statuses reported).
  void endRunning(const std::string& why, int steps = -1);

  /// Under the MultiON protocol: a target ended other than success (the episode is over).
  bool stopped() const noexcept { return stopped_; }
  /// Every target has ended.
  bool allEnded() const noexcept;
  /// The target whose search runs (-1: none started yet).
  int current() const noexcept { return current_; }
  /// The source sequence number of the frame whose status ended the episode (every target
  /// ended, or the MultiON stop); 0 while it runs.
  std::uint64_t endFrame() const noexcept { return end_frame_; }
  EpisodeResult& result() noexcept { return result_; }

 private:
  void startTarget(int index, const dataflow::MissionStatusMsg& status);
  void markFound(int index);
  void finish(int index, TargetOutcome outcome, const std::string& why);

  const sim::Scene& scene_;
  const sim::Episode& episode_;
  const EpisodeRunConfig& config_;
  EpisodeTrace* trace_;
  TargetEnded on_end_;
  GeodesicField field_;
  EpisodeResult result_;
  dataflow::MessageRef<dataflow::GroundTruthMsg> gt_;
  dataflow::MessageRef<dataflow::ObservationMsg> obs_;
  std::uint64_t last_gt_seq_ = ~0ULL;
  struct QueryInfo {
    std::vector<std::string> texts;
    std::string primary;
  };
  std::map<std::uint64_t, QueryInfo> queries_;
  struct Running {
    std::uint64_t query_id = 0;
    int last_step = 0;
    double start_path_m = 0.0;
    std::uint64_t validations_at_start = 0;
    std::uint64_t rejections_at_start = 0;
    std::uint64_t validations = 0;
    std::uint64_t rejections = 0;
    std::uint32_t approach_timeouts = 0;
    std::uint32_t checked_resets = 0;
  };
  std::vector<Running> running_;  ///< Per target.
  int current_ = -1;
  bool stopped_ = false;
  std::uint64_t end_frame_ = 0;
};

}  // namespace divnav::eval
