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
///
/// Relations (issue 17, beyond the paper; a query set with apply_relations): the maps of the
/// query set's relation texts are computed with Q's but not blended; every mapped non-proximity
/// relation of the decomposition multiplies S_comb by its factor map (R0 of
/// query/relation_operators.hpp), and every combined window carries the satisfaction evidence
/// (dataflow::SatisfactionEvidence). The factors are global (a distance transform), so such a
/// query publishes the whole grid every frame. A query set that is not understood stops the
/// stage's output until the next one (the mission ends that target).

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
#include "divnav/query/relation_operators.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav::graph {

struct QueryStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  int full_refresh_ticks = 8;  ///< 0: never (only on a new query set).
  bool combine = true;         ///< Publish S_comb (combined_map) too; false: a blend stage does.
  float alpha = kDefaultBlendAlpha;  ///< S_comb = alpha min_i S_i + (1 - alpha) max_i S_i.
  RelationOperatorConfig relations;  ///< The operators' strength, threshold and radii.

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
  /// The S_comb the stage publishes: the engine's, or with relations applied the constrained one.
  const std::vector<float>& published() const noexcept {
    return relations_.empty() ? engine_.combined() : constrained_;
  }
  /// The evidence of the last frame (valid = false when the query states no constraint).
  const dataflow::SatisfactionEvidence& evidence() const noexcept { return evidence_; }

 private:
  QueryStage(std::string name, const QueryStageConfig& config);
  void publishWindow(int x0, int y0, int x1, int y1, bool full);
  /// Takes the relations and the stated texts of a new query set (layer indices into the
  /// engine's maps). False (and a reason) if a mapped relation's text has no map.
  void prepareRelations(const dataflow::QuerySetMsg& q);
  /// Applies the relations to S_comb (constrained_) and computes the evidence.
  void applyRelations();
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
  bool understood_ = true;              ///< The current query set was understood.

  struct PreparedRelation {
    RelationKind kind = RelationKind::kProximity;
    int layer_a = -1;
    int layer_b = -1;
    float radius_m = -1.0f;
  };
  std::vector<PreparedRelation> relations_;  ///< Mapped non-proximity relations of the query.
  std::vector<int> stated_layers_;           ///< Primary + stated proximity texts (evidence).
  bool evidence_on_ = false;
  RelationScratch scratch_;
  std::vector<float> constrained_;  ///< S_comb with the relation factors.
  std::vector<float> satisfied_;    ///< S_sat.
  dataflow::SatisfactionEvidence evidence_;
};

}  // namespace divnav::graph
