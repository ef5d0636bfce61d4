#include "divnav/graph/query_stage.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>

#include "divnav/dataflow/topics.hpp"

namespace divnav::graph {

using namespace dataflow;

Status QueryStageConfig::validate() const {
  if (Status s = map.validate(); !s) return s;
  if (full_refresh_ticks < 0) {
    return {ErrorCode::kInvalidArgument, "query stage: full_refresh_ticks must be >= 0"};
  }
  if (!(alpha >= 0.0f && alpha <= 1.0f)) {
    return {ErrorCode::kInvalidArgument, "query stage: alpha must be in [0, 1]"};
  }
  if (Status s = relations.validate(); !s) {
    return {s.code(), "query stage: relations: " + s.message()};
  }
  return Status::ok();
}

QueryStage::QueryStage(std::string name, const QueryStageConfig& config)
    : Stage(std::move(name)),
      config_(config),
      replica_(config.map),
      engine_(config.map, config.alpha) {}

Expected<std::unique_ptr<QueryStage>> QueryStage::create(std::string name,
                                                         const QueryStageConfig& config) {
  if (Status s = config.validate(); !s) return s;
  auto stage = std::unique_ptr<QueryStage>(new QueryStage(std::move(name), config));
  const GridGeometry& g = config.map.grid;
  if (Status s = stage->scratch_.reserve(g.size_x, g.size_y); !s) return s;
  stage->constrained_.assign(static_cast<std::size_t>(g.cellCount()), 0.0f);
  stage->satisfied_.assign(stage->constrained_.size(), 0.0f);
  stage->evidence_.texts.reserve(dataflow::SatisfactionEvidence::kMaxPeaks);
  return stage;
}

Status QueryStage::connect(Bus& bus) {
  if (Status s = bus.subscribe(tiles_, topics::kMapTiles, Delivery::kQueue); !s) return s;
  // The replica keeps one message per tile, and a whole map may be in flight after a reload.
  const auto tiles = static_cast<std::size_t>(replica_.tileCount());
  if (Status s = bus.reserve<MapTileMsg>(topics::kMapTiles, 2 * tiles + 16); !s) return s;
  if (Status s = bus.subscribe(queries_, topics::kQuerySet, Delivery::kQueue); !s) return s;
  if (config_.combine) {
    if (Status s = bus.advertise(combined_out_, topics::kCombined, name()); !s) return s;
  }
  return bus.advertise(out_, topics::kSimilarity, name());
}

void QueryStage::tick(const TickContext& ctx) {
  const GridGeometry& g = config_.map.grid;
  const int tiles_x = config_.map.tilesX();
  const std::uint64_t lost_before = tiles_.dropped();
  bool batch_done = false;  // a whole batch (a frame's tiles) arrived, or a newer one started
  while (auto t = tiles_.take()) {
    if (t->grid_size_x != g.size_x || t->grid_size_y != g.size_y ||
        t->cell_size_m != g.cell_size_m || t->feature_dim != config_.map.feature_dim ||
        (!t->isBatchMarker() && t->tile_index != t->tile.tile_y * tiles_x + t->tile.tile_x)) {
      reject("map tile " + std::to_string(t->tile_index),
             Status(ErrorCode::kSizeMismatch, "tile made for another map configuration"));
      continue;
    }
    if (t->batch_id != batch_id_) {
      // A newer batch: an unfinished older one will never complete (its missing tiles were
      // superseded or not sent), so it counts as done.
      batch_done = batch_done || batch_tiles_ > 0;
      batch_id_ = t->batch_id;
      batch_size_ = t->batch_size;
      batch_tiles_ = 0;
    }
    map_epoch_ = t->map_epoch;
    if (t->header.source_seq >= last_header_.source_seq) last_header_ = t->header;
    if (t->isBatchMarker()) {
      batch_done = true;
    } else {
      const int index = t->tile_index;
      if (Status s = replica_.put(std::move(t)); !s) {
        reject("map tile " + std::to_string(index), s);
        continue;
      }
      ++tiles_applied_;
      if (++batch_tiles_ >= batch_size_) batch_done = true;
    }
  }
  lost("map tiles", tiles_.dropped() - lost_before);
  if (batch_done) {
    pending_ = true;
    batch_tiles_ = 0;  // a repeated tile of the same batch starts a new count
    partial_since_ns_ = -1;
  } else if (batch_tiles_ > 0) {
    // Part of a batch: its other tiles are on their way. Act on the part only if the rest has
    // not come within max_wait_ms (a producer that stopped mid-batch; counted stale).
    if (partial_since_ns_ < 0) partial_since_ns_ = ctx.now_ns;
    if (releasedByInput() && ctx.now_ns - partial_since_ns_ >= maxWaitNs()) {
      pending_ = true;
      batch_tiles_ = 0;
      partial_since_ns_ = -1;
      health().addStale(1);
    }
  }

  bool new_query = false;
  auto apply = [&](const QuerySetMsg& q) {
    Status s = q.validate();
    if (s && q.decomposition.understood && q.embedding_dim != config_.map.feature_dim) {
      s = Status(ErrorCode::kSizeMismatch, "embedding dim differs from the map's");
    }
    if (s && q.decomposition.understood) {
      std::vector<float> all = q.embeddings;
      all.insert(all.end(), q.relation_embeddings.begin(), q.relation_embeddings.end());
      s = engine_.setQueries(all, static_cast<int>(q.texts.size() + q.relation_texts.size()),
                             static_cast<int>(q.texts.size()));
    }
    if (!s) {
      reject("query set " + std::to_string(q.query_id), s);
      return;
    }
    query_id_ = q.query_id;
    understood_ = q.decomposition.understood;
    prepareRelations(q);
    new_query = true;
  };
  inbox_.collect(queries_);
  if (!releasedByInput()) {
    if (const QuerySetMsg* q = inbox_.next(0, false)) apply(*q);
    if (engine_.queryCount() == 0 || !understood_) return;
  } else {
    // Once per frame (a whole batch), not per tile, and not for a query set alone: in lockstep
    // the query set and the frame it is first used for arrive in the same step. A frame is
    // queried with the query in force for it (QueryInbox); one seen under a query whose set
    // has not come yet waits for it (at most max_wait_ms).
    if (!pending_) return;
    const std::uint64_t epoch = last_header_.query_epoch;
    if (inbox_.waitingFor(epoch)) {
      if (pending_since_ns_ < 0) pending_since_ns_ = ctx.now_ns;
      if (ctx.now_ns - pending_since_ns_ < maxWaitNs()) return;
      health().addStale(1);
    }
    pending_since_ns_ = -1;
    if (const QuerySetMsg* q = inbox_.next(epoch, true)) apply(*q);
    if (engine_.queryCount() == 0 || !understood_) {
      pending_ = false;
      return;
    }
    new_query = query_id_ != queried_id_;
  }
  // On a timer (and in lockstep) every tick acts: the tiles of a tick are the frame's.
  pending_ = false;
  queried_id_ = query_id_;
  (void)noteInputAge(last_header_, ctx.now_ns, "map tiles");
  const SimilarityUpdateStats stats = engine_.update(replica_.tiles(), replica_.generation());
  ++ticks_since_full_;
  const bool refresh = config_.full_refresh_ticks > 0 &&
                       ticks_since_full_ >= static_cast<std::uint64_t>(config_.full_refresh_ticks);
  if (evidence_on_) applyRelations();
  // Relation factors are global: such a query publishes the whole grid every frame.
  if (new_query || stats.full_pass || refresh || !relations_.empty()) {
    publishWindow(0, 0, g.size_x, g.size_y, true);
    return;
  }
  const auto& changed = engine_.lastChangedCells();
  if (changed.empty()) {
    // Nothing changed: an empty window still tells blend and select this frame is done.
    publishWindow(0, 0, 0, 0, false);
    return;
  }
  int x0 = g.size_x, y0 = g.size_y, x1 = 0, y1 = 0;
  for (int linear : changed) {
    const int ix = linear % g.size_x;
    const int iy = linear / g.size_x;
    x0 = std::min(x0, ix);
    y0 = std::min(y0, iy);
    x1 = std::max(x1, ix + 1);
    y1 = std::max(y1, iy + 1);
  }
  publishWindow(x0, y0, x1, y1, false);
}

void QueryStage::publishWindow(int x0, int y0, int x1, int y1, bool full) {
  const CellWindow w{x0, y0, x1 - x0, y1 - y0};
  const int n = engine_.blendedCount();  // the relation texts' maps stay here
  for (int q = 0; q < n; ++q)
    layer_ptrs_[static_cast<std::size_t>(q)] = engine_.similarity(q).data();
  if (!publishLayers(out_, w, full, std::span(layer_ptrs_.data(), static_cast<std::size_t>(n)),
                     "similarity buffers (pool exhausted)")) {
    return;
  }
  if (full) ticks_since_full_ = 0;
  health().setLastSourceSeq(last_header_.source_seq);
  if (!config_.combine) return;
  // The same window of S_comb (the engine blended every recomputed cell as it went; with
  // relations, the constrained S_comb).
  const float* combined[] = {published().data()};
  (void)publishLayers(combined_out_, w, full, combined, "combined-map buffers (pool exhausted)");
}

void QueryStage::prepareRelations(const QuerySetMsg& q) {
  relations_.clear();
  stated_layers_.clear();
  evidence_ = {};
  evidence_on_ = false;
  const Decomposition& d = q.decomposition;
  if (!q.apply_relations || !d.understood || d.relations.empty()) return;
  const auto layerOf = [&](const std::string& text) {
    for (std::size_t i = 0; i < q.texts.size(); ++i) {
      if (q.texts[i] == text) return static_cast<int>(i);
    }
    for (std::size_t i = 0; i < q.relation_texts.size(); ++i) {
      if (q.relation_texts[i] == text) return static_cast<int>(q.texts.size() + i);
    }
    return -1;
  };
  stated_layers_.push_back(0);  // the primary
  for (const RelationConstraint& r : d.relations) {
    const bool operator_kind = r.mapped && r.kind != RelationKind::kProximity;
    if (!operator_kind) {
      // A proximity (or validation-only) relation: its text, when in Q, is part of what a
      // satisfying place has.
      for (const std::string& t : r.related) {
        const int layer = layerOf(t);
        if (layer >= 0 && layer < static_cast<int>(q.texts.size()) &&
            std::find(stated_layers_.begin(), stated_layers_.end(), layer) ==
                stated_layers_.end()) {
          stated_layers_.push_back(layer);
        }
      }
      continue;
    }
    PreparedRelation p;
    p.kind = r.kind;
    p.layer_a = layerOf(r.related.front());
    p.layer_b = r.related.size() > 1 ? layerOf(r.related[1]) : -1;
    p.radius_m = r.radius_m ? *r.radius_m : -1.0f;
    if (p.layer_a < 0 || (r.kind == RelationKind::kBetween && p.layer_b < 0)) {
      spdlog::warn("[{}] query {}: relation '{}' has no map of its text: not applied", name(),
                   q.query_id, r.relation);
      continue;
    }
    relations_.push_back(p);
  }
  evidence_on_ = true;
}

void QueryStage::applyRelations() {
  const GridGeometry& g = config_.map.grid;
  const RelationGrid grid{g.size_x, g.size_y, static_cast<float>(g.cell_size_m)};
  const std::size_t n = grid.cells();
  const std::vector<float>& comb = engine_.combined();
  std::copy(comb.begin(), comb.end(), constrained_.begin());
  // S_sat: the minimum over the stated texts.
  const std::vector<float>& first = engine_.similarity(stated_layers_.front());
  std::copy(first.begin(), first.end(), satisfied_.begin());
  for (std::size_t k = 1; k < stated_layers_.size(); ++k) {
    const std::vector<float>& m = engine_.similarity(stated_layers_[k]);
    for (std::size_t c = 0; c < n; ++c) satisfied_[c] = std::min(satisfied_[c], m[c]);
  }
  const float o = config_.relations.score_offset;
  for (const PreparedRelation& r : relations_) {
    RelationMaps maps;
    maps.related = engine_.similarity(r.layer_a).data();
    maps.related_b = r.layer_b >= 0 ? engine_.similarity(r.layer_b).data() : nullptr;
    if (Status s = relationFactor(grid, r.kind, maps, r.radius_m, config_.relations, scratch_);
        !s) {
      reject("relation " + std::string(relationKindName(r.kind)), s);
      continue;
    }
    applyRelationFactor(constrained_.data(), scratch_.factor(), n, o, constrained_.data());
    applyRelationFactor(satisfied_.data(), scratch_.factor(), n, o, satisfied_.data());
  }
  const auto peakOf = [n](const float* m, int layer) {
    dataflow::TextPeak p;
    p.layer = layer;
    p.value = -std::numeric_limits<float>::infinity();
    for (std::size_t c = 0; c < n; ++c) {
      if (m[c] > p.value) {
        p.value = m[c];
        p.cell = static_cast<int>(c);
      }
    }
    if (p.cell < 0) p.value = 0.0f;
    return p;
  };
  evidence_.valid = true;
  evidence_.texts.clear();
  evidence_.level = std::numeric_limits<float>::infinity();
  for (const int layer : stated_layers_) {
    evidence_.texts.push_back(peakOf(engine_.similarity(layer).data(), layer));
    evidence_.level = std::min(evidence_.level, evidence_.texts.back().value);
  }
  for (const PreparedRelation& r : relations_) {
    for (const int layer : {r.layer_a, r.layer_b}) {
      const bool seen = std::any_of(evidence_.texts.begin(), evidence_.texts.end(),
                                    [&](const dataflow::TextPeak& t) { return t.layer == layer; });
      if (layer >= 0 && !seen &&
          evidence_.texts.size() < dataflow::SatisfactionEvidence::kMaxPeaks) {
        evidence_.texts.push_back(peakOf(engine_.similarity(layer).data(), layer));
      }
    }
  }
  const dataflow::TextPeak sat = peakOf(satisfied_.data(), -1);
  evidence_.peak = sat.value;
  evidence_.peak_cell = sat.cell;
}

bool QueryStage::publishLayers(Publisher<MapWindowMsg>& out, const CellWindow& w, bool full,
                               std::span<const float* const> layers, const char* what) {
  Loan<MapWindowMsg> msg = out.loan();
  if (!msg) {
    lost(what, 1);
    return false;
  }
  const GridGeometry& g = config_.map.grid;
  msg->header = last_header_;
  msg->query_id = query_id_;
  msg->map_epoch = map_epoch_;
  msg->grid_size_x = g.size_x;
  msg->grid_size_y = g.size_y;
  msg->window = w;
  msg->layers = static_cast<int>(layers.size());
  msg->alpha = engine_.alpha();
  msg->full = full;
  if (&out == &combined_out_ && evidence_on_) {
    msg->evidence.valid = evidence_.valid;
    msg->evidence.level = evidence_.level;
    msg->evidence.peak = evidence_.peak;
    msg->evidence.peak_cell = evidence_.peak_cell;
    msg->evidence.texts.assign(evidence_.texts.begin(), evidence_.texts.end());
  } else {
    msg->evidence.valid = false;
    msg->evidence.texts.clear();
  }
  msg->values.resize(static_cast<std::size_t>(w.cells()) * layers.size());
  float* dst = msg->values.data();
  for (const float* layer : layers) dst = copyWindowOut(layer, g.size_x, w, dst);
  out.publish(std::move(msg));
  return true;
}

}  // namespace divnav::graph
