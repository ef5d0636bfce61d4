#pragma once
/// @file query_stage.hpp
/// The similarity query (dataflow.md): holds the newest message of every tile of the map stream
/// by reference (TileReplica: no copy of the map), computes S_i and S_comb incrementally for the
/// tiles that came, a full pass on a new query set, and publishes the changed window of every S_i
/// (similarity_maps) and, with `combine` (the default), the same window of S_comb
/// (combined_map): S_comb is computed once, here, where the map is. `combine: false` leaves
/// S_comb to a separate blend stage (blend_stage.hpp; a deployment that blends elsewhere). Every
/// `full_refresh_ticks` the whole grid is published, so a late or restarted reader catches up.
///
/// Frames: tiles come in batches (map_tile_msg.hpp). Released by input, the stage acts once a
/// batch is whole (or a newer one starts, or part of one has waited max_wait_ms), so it publishes
/// one window per frame; a frame that changed nothing gets an empty window, so downstream
/// stages know the frame is done ("not yet" is never mistaken for "nothing").

#include <array>
#include <span>
#include <vector>

#include "divnav/dataflow/map_tile_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/graph/query_inbox.hpp"
#include "divnav/graph/tile_replica.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav::graph {

struct QueryStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  int full_refresh_ticks = 8;  ///< 0: never (only on a new query set).
  bool combine = true;         ///< Publish S_comb (combined_map) too; false: a blend stage does.
  float alpha = kDefaultBlendAlpha;  ///< S_comb = alpha min_i S_i + (1 - alpha) max_i S_i.

  Status validate() const;
};

class QueryStage final : public dataflow::Stage {
 public:
  /// A bad config is an error here (kInvalidArgument), never replaced by defaults.
  static Expected<std::unique_ptr<QueryStage>> create(std::string name,
                                                      const QueryStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  const TileReplica& replica() const noexcept { return replica_; }
  const SimilarityEngine& engine() const noexcept { return engine_; }
  std::uint64_t tilesApplied() const noexcept { return tiles_applied_; }

 private:
  QueryStage(std::string name, const QueryStageConfig& config);
  void publishWindow(int x0, int y0, int x1, int y1, bool full);
  /// Publishes window w of the dense maps `layers` (grid-sized each) on `out`; false (counted
  /// lost) when no buffer is free.
  bool publishLayers(dataflow::Publisher<dataflow::MapWindowMsg>& out,
                     const dataflow::CellWindow& w, bool full, std::span<const float* const> layers,
                     const char* what);

  QueryStageConfig config_;
  TileReplica replica_;
  SimilarityEngine engine_;
  dataflow::Subscription<dataflow::MapTileMsg> tiles_;
  dataflow::Subscription<dataflow::QuerySetMsg> queries_;
  QueryInbox inbox_;
  std::array<const float*, 64> layer_ptrs_{};  ///< The S_i maps of a window (scratch).
  dataflow::Publisher<dataflow::MapWindowMsg> out_;
  dataflow::Publisher<dataflow::MapWindowMsg> combined_out_;
  dataflow::MsgHeader last_header_;
  std::uint64_t query_id_ = 0;
  std::uint64_t map_epoch_ = 0;
  std::uint64_t tiles_applied_ = 0;
  std::uint64_t ticks_since_full_ = 0;
  std::uint64_t batch_id_ = 0;  ///< Batch whose tiles are being counted.
  int batch_size_ = 0;
  int batch_tiles_ = 0;
  bool pending_ = false;  ///< Tiles of a whole batch arrived and were not yet queried.
  std::int64_t pending_since_ns_ = -1;  ///< Released by input: waiting for the frame's query.
  std::int64_t partial_since_ns_ = -1;  ///< Since when part of a batch has been here.
  std::uint64_t queried_id_ = 0;        ///< The query of the last published window.
};

}  // namespace divnav::graph
