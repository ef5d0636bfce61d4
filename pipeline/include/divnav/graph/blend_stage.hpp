#pragma once
/// @file blend_stage.hpp
/// Min/max blending (dataflow.md, method.md section 7): S_comb = alpha min_i S_i + (1 - alpha)
/// max_i S_i over the windows of S_i it receives; publishes the same windows of S_comb. A query's
/// output starts with its first full window (the query stage sends one per new query set and
/// periodically), so a consumer never sees a half-initialised map.

#include <vector>

#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/query/blend.hpp"

namespace divnav::graph {

struct BlendStageConfig {
  float alpha = kDefaultBlendAlpha;
};

class BlendStage final : public dataflow::Stage {
 public:
  BlendStage(std::string name, const BlendStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  /// Dense S_comb of the current query (empty until its first full window).
  const std::vector<float>& combined() const noexcept { return combined_; }

 private:
  BlendStageConfig config_;
  dataflow::Subscription<dataflow::MapWindowMsg> similarity_;
  dataflow::Publisher<dataflow::MapWindowMsg> out_;
  std::vector<float> dense_;  ///< layers x cells of the current query.
  std::vector<float> combined_;
  std::vector<const float*> row_ptrs_;  ///< One row of every S_i (blend scratch).
  std::uint64_t query_id_ = 0;
  int layers_ = 0;
  int size_x_ = 0;
  int size_y_ = 0;
  bool complete_ = false;
};

}  // namespace divnav::graph
