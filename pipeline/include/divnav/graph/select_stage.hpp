#pragma once
/// @file select_stage.hpp
/// Candidate selection (dataflow.md, method.md section 8): frontier and cluster candidates scored
/// by S_comb, and the greedy goal with stickiness, from the latest layers, S_comb and robot pose.
/// Publishes the scored candidates with the chosen one. Planning a path to it is added by the
/// navigation layer.

#include <optional>
#include <vector>

#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/layers_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/nav/cluster_extractor.hpp"
#include "divnav/nav/frontier_extractor.hpp"
#include "divnav/nav/goal_selector.hpp"

namespace divnav::graph {

struct SelectStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  nav::FrontierConfig frontier;
  nav::ClusterConfig cluster;
  nav::GoalSelectorConfig goal;
};

class SelectStage final : public dataflow::Stage {
 public:
  SelectStage(std::string name, const SelectStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  const std::vector<float>& combined() const noexcept { return combined_; }

 private:
  SelectStageConfig config_;
  nav::FrontierExtractor frontiers_;
  nav::ClusterExtractor clusters_;
  nav::GoalSelector selector_;
  dataflow::Subscription<dataflow::MapWindowMsg> combined_in_;
  dataflow::Subscription<dataflow::LayersMsg> layers_in_;
  dataflow::Subscription<dataflow::PoseMsg> pose_in_;
  dataflow::Publisher<dataflow::CandidatesMsg> out_;
  dataflow::MessageRef<dataflow::LayersMsg> layers_;
  std::vector<float> combined_;
  std::vector<nav::NavCandidate> frontier_out_;
  std::vector<nav::NavCandidate> cluster_out_;
  std::vector<nav::NavCandidate> all_;
  std::optional<nav::Pose2D> pose_;
  std::uint64_t pose_seq_ = 0;  ///< Source frame of pose_.
  bool frame_pending_ = false;  ///< An S_comb window arrived and was not yet decided on.
  std::int64_t pending_since_ns_ = 0;
  dataflow::MsgHeader last_header_;
  std::uint64_t query_id_ = 0;
  bool complete_ = false;
};

}  // namespace divnav::graph
