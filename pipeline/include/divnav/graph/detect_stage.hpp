#pragma once
/// @file detect_stage.hpp
/// Open-vocabulary detection of the primary target (dataflow.md): the newest observation and the
/// current query set (primary = texts[0]) -> DetectionsMsg on `detections`, through any Detector
/// (the simulated detector in simulation, YOLO-World on a robot). Header copied from the
/// observation; query_id from the query set. Nothing is published before the first query set.
///
/// position_W of each detection comes from the depth image, not from ground truth: the median of
/// the valid depths (finite, > 0, <= max_depth_m) inside the box, back-projected through the box
/// centre with the observation's intrinsics and T_W_C. Without enough valid depth pixels
/// (min_depth_pixels) has_position is false. Detection::instance_id is simulation ground truth and
/// is passed through for the evaluation only.

#include <memory>
#include <vector>

#include "divnav/dataflow/detections_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/graph/query_inbox.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/perception/detector.hpp"

namespace divnav::graph {

struct DetectStageConfig {
  int expected_dim = 0;          ///< Query sets with another embedding_dim are rejected (0: any).
  double max_depth_m = 10.0;     ///< Depths beyond this do not count for position_W.
  int min_depth_pixels = 5;      ///< Fewer valid depth pixels in the box: no position.
  bool all_query_texts = false;  ///< Ask for every text of Q, not only the primary.
};

/// Median valid depth in `box`, back-projected through the box centre to the world frame.
/// False if fewer than `min_pixels` valid depths. `scratch` is reused (no allocation once sized).
bool detectionPositionFromDepth(const dataflow::ObservationMsg& obs, const PixelBox& box,
                                double max_depth_m, int min_pixels, std::vector<float>& scratch,
                                double out_W[3]);

class DetectStage final : public dataflow::Stage {
 public:
  /// `keep_alive` holds whatever the detector refers to (the simulated scene); may be null.
  DetectStage(std::string name, const DetectStageConfig& config, std::unique_ptr<Detector> detector,
              std::shared_ptr<const void> keep_alive = nullptr);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  std::uint64_t framesDetected() const noexcept { return frames_; }
  std::uint64_t currentQueryId() const noexcept { return query_id_; }

 private:
  DetectStageConfig config_;
  std::shared_ptr<const void> keep_alive_;
  std::unique_ptr<Detector> detector_;
  dataflow::Subscription<dataflow::ObservationMsg> observations_;
  dataflow::MessageRef<dataflow::ObservationMsg> held_;  ///< Waiting for its query set.
  std::int64_t held_since_ns_ = 0;
  dataflow::Subscription<dataflow::QuerySetMsg> queries_;
  QueryInbox inbox_;
  dataflow::Publisher<dataflow::DetectionsMsg> out_;
  std::vector<std::string> classes_;
  std::uint64_t query_id_ = 0;
  std::vector<Detection> detections_;
  std::vector<float> depth_scratch_;
  std::uint64_t frames_ = 0;
};

/// The detect stage of a model-card detector (backend: torchscript | opencv: the card's backend
/// must be that one; model: whichever it names; models/model_loader.hpp), from the rest of its
/// config (`f` has read name and backend): model_card, expected_dim, max_depth_m,
/// min_depth_pixels, all_query_texts. The boxes go through the same path as the simulated
/// detector's (position from depth, the mission's consensus filter on S_comb).
Expected<std::unique_ptr<DetectStage>> makeModelDetectStage(ConfigFields& f, std::string name,
                                                            const std::string& backend);

}  // namespace divnav::graph
