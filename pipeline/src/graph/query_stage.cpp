#include "divnav/graph/query_stage.hpp"

#include <algorithm>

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
  return std::unique_ptr<QueryStage>(new QueryStage(std::move(name), config));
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
    if (s && q.embedding_dim != config_.map.feature_dim) {
      s = Status(ErrorCode::kSizeMismatch, "embedding dim differs from the map's");
    }
    if (s) s = engine_.setQueries(q.embeddings, static_cast<int>(q.texts.size()));
    if (!s) {
      reject("query set " + std::to_string(q.query_id), s);
      return;
    }
    query_id_ = q.query_id;
    new_query = true;
  };
  inbox_.collect(queries_);
  if (!releasedByInput()) {
    if (const QuerySetMsg* q = inbox_.next(0, false)) apply(*q);
    if (engine_.queryCount() == 0) return;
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
    if (engine_.queryCount() == 0) return;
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
  if (new_query || stats.full_pass || refresh) {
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
  const int n = engine_.queryCount();
  for (int q = 0; q < n; ++q)
    layer_ptrs_[static_cast<std::size_t>(q)] = engine_.similarity(q).data();
  if (!publishLayers(out_, w, full, std::span(layer_ptrs_.data(), static_cast<std::size_t>(n)),
                     "similarity buffers (pool exhausted)")) {
    return;
  }
  if (full) ticks_since_full_ = 0;
  health().setLastSourceSeq(last_header_.source_seq);
  if (!config_.combine) return;
  // The same window of S_comb (the engine blended every recomputed cell as it went).
  const float* combined[] = {engine_.combined().data()};
  (void)publishLayers(combined_out_, w, full, combined, "combined-map buffers (pool exhausted)");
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
  msg->values.resize(static_cast<std::size_t>(w.cells()) * layers.size());
  float* dst = msg->values.data();
  for (const float* layer : layers) dst = copyWindowOut(layer, g.size_x, w, dst);
  out.publish(std::move(msg));
  return true;
}

}  // namespace divnav::graph
