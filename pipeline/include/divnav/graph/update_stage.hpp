#pragma once
/// @file update_stage.hpp
/// The uncertainty update (dataflow.md): owns the belief map, fuses every frame's measurements in
/// order, publishes the changed tiles and the binary layers, resets the searched map C when a new
/// query starts and when the mission asks for it within a query (a frame's header.search_epoch
/// grew: no goal was left, OneMap resets C and searches on; the count travels mission action ->
/// sim -> frame, so the reset lands on the same frame in lockstep and over DDS), and checkpoints
/// the map with its stream position so a restart loses nothing (after a reload the first fused
/// frame of the current query only sets the count: C came back from the checkpoint).
///
/// Restart contract: the map on disk records the last fused source_seq. Measurements come over a
/// durable stream (the integrate side keeps the last N frames for a late reader); after a reload
/// every measurement with source_seq <= the recorded one is skipped, the rest fused in order, so
/// the final map equals a run without the restart as long as the outage plus the checkpoint
/// interval fit in the durable depth.

#include <string>
#include <vector>

#include "divnav/dataflow/cell_measurements_msg.hpp"
#include "divnav/dataflow/layers_msg.hpp"
#include "divnav/dataflow/map_tile_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/graph/checkpoint_writer.hpp"
#include "divnav/graph/query_inbox.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/map/exploration_layers.hpp"

namespace divnav::graph {

struct UpdateStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  /// Checkpoint folder (map/map_checkpoint.hpp), written off the tick by a CheckpointWriter.
  /// Empty: no checkpoints.
  std::string checkpoint_path;
  int checkpoint_every = 4;  ///< Commit every N published batches (frames), and on stop().
  double footprint_half_size_m = 1.0;  ///< First frame: the robot's own 2 x 2 m counts as seen...
  float footprint_bonus = 10.0f;       ///< ...with this precision (OneMap).
};

class UpdateStage final : public dataflow::Stage {
 public:
  UpdateStage(std::string name, const UpdateStageConfig& config, BeliefMap map,
              std::unique_ptr<CheckpointWriter> writer = nullptr);
  ~UpdateStage() override;
  /// Opens the checkpoint folder if configured (an unusable folder is an error here).
  static Expected<std::unique_ptr<UpdateStage>> create(std::string name,
                                                       const UpdateStageConfig& config);

  Status connect(dataflow::Bus& bus) override;
  /// Loads the checkpoint if one exists (a corrupt or mismatched one is an error: the operator
  /// decides, nothing is silently thrown away).
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;
  void stop() override;

  const BeliefMap& map() const noexcept { return map_; }
  std::uint64_t lastSourceSeq() const noexcept { return last_source_seq_; }
  std::uint64_t framesFused() const noexcept { return frames_fused_; }
  std::uint64_t replayedSkipped() const noexcept { return replayed_skipped_; }
  /// Times a frame before the newest one in number came with a newer stamp (the source
  /// restarted its numbering): its frames are taken as new.
  std::uint64_t sourceRestarts() const noexcept { return source_restarts_; }
  /// Frames that arrived after a newer one (reordered on the way) and were fused then.
  std::uint64_t lateFused() const noexcept { return late_fused_; }
  /// Commits everything published so far and waits for it (stop() does; tests). Ticks never wait.
  Status checkpoint();
  /// The background writer (nullptr without a checkpoint folder).
  const CheckpointWriter* checkpointWriter() const noexcept { return writer_.get(); }

 private:
  /// Publishes the tiles changed since the last batch as one batch; an empty batch (a marker)
  /// when `progressed` but no tile changed.
  void publishChangedTiles(bool progressed);
  /// Resets C when the frame's search_epoch (of the current query) is above the count seen.
  void applySearchEpoch(const dataflow::MsgHeader& h);
  void publishLayers();
  CheckpointMark mark() const noexcept;

  UpdateStageConfig config_;
  BeliefMap map_;
  ExplorationScratch layers_scratch_;
  dataflow::Subscription<dataflow::CellMeasurementsMsg> measurements_;
  dataflow::Subscription<dataflow::QuerySetMsg> queries_;
  QueryInbox inbox_;
  dataflow::Publisher<dataflow::MapTileMsg> tiles_out_;
  dataflow::Publisher<dataflow::LayersMsg> layers_out_;
  std::vector<std::uint64_t> published_version_;  ///< Per tile index; 0 = never published.
  dataflow::MsgHeader last_header_;
  std::uint64_t last_source_seq_ = 0;
  std::uint64_t query_id_ = 0;
  std::uint32_t checked_resets_ = 0;  ///< Of query_id_: the frames' header.search_epoch.
  bool adopt_checked_resets_ = false;
  std::uint64_t map_epoch_ = 0;
  std::uint64_t frames_fused_ = 0;
  std::uint64_t replayed_skipped_ = 0;
  std::uint64_t source_restarts_ = 0;
  /// Bit i: frame last_source_seq_ - i is in the map (i < 64). All set after a reload (what the
  /// checkpoint holds is not known frame by frame: everything up to its position counts as in).
  std::uint64_t fused_window_ = ~std::uint64_t{0};
  std::uint64_t late_fused_ = 0;  ///< Frames that came after a newer one and were fused late.
  std::uint64_t ticks_ = 0;
  std::uint64_t batch_id_ = 0;
  bool layers_dirty_ = true;
  bool republish_ = false;  ///< A reload: publish every tile at the next tick.
  /// Released by input: a frame waiting for the query set in force for it.
  dataflow::MessageRef<dataflow::CellMeasurementsMsg> held_;
  std::int64_t held_since_ns_ = -1;
  std::unique_ptr<CheckpointWriter> writer_;
};

}  // namespace divnav::graph
