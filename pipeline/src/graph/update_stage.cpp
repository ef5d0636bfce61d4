#include "divnav/graph/update_stage.hpp"

#include <spdlog/spdlog.h>

#include "divnav/dataflow/topics.hpp"
#include "divnav/map/map_checkpoint.hpp"

namespace divnav::graph {

using namespace dataflow;

UpdateStage::UpdateStage(std::string name, const UpdateStageConfig& config, BeliefMap map,
                         std::unique_ptr<CheckpointWriter> writer)
    : Stage(std::move(name)), config_(config), map_(std::move(map)), writer_(std::move(writer)) {
  published_version_.assign(static_cast<std::size_t>(map_.tilesX()) * map_.tilesY(), 0);
}

UpdateStage::~UpdateStage() = default;

Expected<std::unique_ptr<UpdateStage>> UpdateStage::create(std::string name,
                                                           const UpdateStageConfig& config) {
  if (config.checkpoint_every < 1) {
    return Status(ErrorCode::kInvalidArgument, "update stage: checkpoint_every must be >= 1");
  }
  auto map = BeliefMap::create(config.map);
  if (!map) return map.status();
  std::unique_ptr<CheckpointWriter> writer;
  if (!config.checkpoint_path.empty()) {
    auto store = CheckpointStore::open(config.checkpoint_path, config.map);
    if (!store) return store.status();
    if (!store->folderError().empty()) {
      spdlog::error("[{}] {}; the stage runs without a checkpoint and retries at every batch", name,
                    store->folderError());
    }
    writer = std::make_unique<CheckpointWriter>(std::move(*store), map->tilesX() * map->tilesY(),
                                                config.checkpoint_every);
  }
  return std::make_unique<UpdateStage>(std::move(name), config, std::move(*map), std::move(writer));
}

Status UpdateStage::connect(Bus& bus) {
  if (Status s = bus.subscribe(measurements_, topics::kCellMeasurements, Delivery::kQueue); !s) {
    return s;
  }
  if (Status s = bus.subscribe(queries_, topics::kQuerySet, Delivery::kQueue); !s) return s;
  // A reload publishes every tile at once: allow that many in flight, as many again for a query
  // stage's replica (it holds the newest version of each tile, graph/tile_replica.hpp), and as
  // many again for the checkpoint writer, which holds the newest version of each tile until it
  // is on disk.
  const std::size_t tiles = published_version_.size() * (writer_ ? 3 : 2) + 16;
  if (Status s = bus.advertise(tiles_out_, topics::kMapTiles, name(), tiles); !s) return s;
  if (writer_) {
    // The writer reads the tiles this stage publishes: the same messages, no copy.
    Subscription<MapTileMsg> own;
    if (Status s =
            bus.subscribe(own, topics::kMapTiles, Delivery::kQueue, &writer_->wake(), nullptr);
        !s) {
      return s;
    }
    writer_->setInput(own);
  }
  return bus.advertise(layers_out_, topics::kLayers, name());
}

Status UpdateStage::start() {
  if (writer_ == nullptr || !CheckpointStore::exists(config_.checkpoint_path)) {
    if (writer_) writer_->start();
    return Status::ok();
  }
  CheckpointMeta meta;
  if (Status s = CheckpointStore::load(config_.checkpoint_path, map_, &meta); !s) return s;
  last_source_seq_ = meta.last_source_seq;
  map_epoch_ = meta.map_epoch;
  query_id_ = meta.query_id;
  batch_id_ = meta.batch_id;
  adopt_checked_resets_ = true;  // C came back as it was: the next frame gives the count
  last_header_.source_seq = last_source_seq_;
  last_header_.source_stamp_ns = meta.last_source_stamp_ns;  // the republished tiles' true age
  writer_->start();
  std::fill(published_version_.begin(), published_version_.end(), 0);
  republish_ = true;
  spdlog::info("[{}] reloaded {} ({} tiles, last fused frame {}, query {})", name(),
               config_.checkpoint_path, map_.allocatedTiles().size(), last_source_seq_, query_id_);
  return Status::ok();
}

void UpdateStage::tick(const TickContext& ctx) {
  ++ticks_;
  const bool by_input = releasedByInput();
  bool progressed = false;  // a frame fused or the searched map reset: readers get a batch
  auto applyQuery = [&](const QuerySetMsg& q) {
    if (q.query_id <= query_id_) return;
    map_.resetChecked();  // a new query: the searched map C starts empty
    query_id_ = q.query_id;
    checked_resets_ = 0;
    adopt_checked_resets_ = false;
    layers_dirty_ = true;
  };
  inbox_.collect(queries_);
  if (!by_input) {
    if (const QuerySetMsg* q = inbox_.next(0, false)) {
      applyQuery(*q);
      progressed = true;  // on a timer the reset goes out at once
    }
  }
  const std::uint64_t lost_before = measurements_.dropped();
  for (;;) {
    if (!held_) held_ = measurements_.take();
    if (!held_) break;
    if (by_input) {
      // Released by input: the searched map is reset before the first frame of a new query is
      // fused, as in lockstep (where the query set and that frame arrive in the same step); a
      // frame seen under a query whose set has not come yet waits for it (max_wait_ms).
      const std::uint64_t epoch = held_->header.query_epoch;
      if (inbox_.waitingFor(epoch)) {
        if (held_since_ns_ < 0) held_since_ns_ = ctx.now_ns;
        if (ctx.now_ns - held_since_ns_ < maxWaitNs()) break;
        (void)noteInputAge(held_->header, ctx.now_ns, "cell measurements (query set late)");
        health().addStale(1);
      }
      if (const QuerySetMsg* q = inbox_.next(epoch, true)) applyQuery(*q);
    }
    held_since_ns_ = -1;
    MessageRef<CellMeasurementsMsg> m = std::move(held_);
    const std::uint64_t seq = m->header.source_seq;
    // A frame at or before the newest one fused: already in the map (replayed after a restart,
    // or a duplicate), unless it is a recent one that never came (reordered on the way): that
    // one is fused now, late, and counted stale.
    bool late = false;
    if (seq != 0 && seq < last_source_seq_ && m->header.source_stamp_ns != 0 &&
        last_header_.source_stamp_ns != 0 &&
        m->header.source_stamp_ns > last_header_.source_stamp_ns) {
      // Before the newest frame in number but newer in time: not a replay (a replayed or
      // reordered frame is older) but a source that restarted its numbering (a restarted ingest
      // process counts from 1 again). Its frames are new. (A copy of the newest frame sent again
      // with a new stamp has the same number: skipped below, as a copy.)
      ++source_restarts_;
      spdlog::warn("[{}] frame {} is newer than frame {}: the source restarted its numbering (#{})",
                   name(), seq, last_source_seq_, source_restarts_);
      last_source_seq_ = 0;
      fused_window_ = 0;
    }
    if (seq != 0 && seq <= last_source_seq_) {
      const std::uint64_t back = last_source_seq_ - seq;
      if (back >= 64 || (fused_window_ >> back & 1u) != 0) {
        ++replayed_skipped_;
        continue;
      }
      late = true;
    }
    const GridGeometry& g = map_.grid();
    if (m->grid_size_x != g.size_x || m->grid_size_y != g.size_y ||
        m->cell_size_m != g.cell_size_m) {
      reject("measurements " + std::to_string(seq),
             Status(ErrorCode::kSizeMismatch, "made for another grid"));
      continue;
    }
    applySearchEpoch(m->header);  // before the frame: it is the first of the new search
    if (Status s = map_.integrate(m->cells); !s) {
      reject("measurements " + std::to_string(seq), s);
      continue;
    }
    if (frames_fused_ == 0 && last_source_seq_ == 0 && config_.footprint_bonus > 0.0f) {
      (void)map_.addFootprintBonus(m->cells.camera_x_m, m->cells.camera_y_m,
                                   config_.footprint_half_size_m, config_.footprint_bonus);
    }
    ++frames_fused_;
    layers_dirty_ = true;
    progressed = true;
    if (late) {
      fused_window_ |= std::uint64_t{1} << (last_source_seq_ - seq);
      ++late_fused_;
      health().addStale(1);
      if (late_fused_ <= 5 || late_fused_ % 100 == 0) {
        spdlog::warn("[{}] frame {} came after frame {} (reordered on the way): fused late (#{})",
                     name(), seq, last_source_seq_, late_fused_);
      }
      continue;
    }
    if (seq != 0) {
      const std::uint64_t ahead = seq - last_source_seq_;
      fused_window_ = (ahead >= 64 ? 0 : fused_window_ << ahead) | 1u;
    }
    last_source_seq_ = seq;
    last_header_ = m->header;
    health().setLastSourceSeq(seq);
    (void)noteInputAge(m->header, ctx.now_ns, "cell measurements");
  }
  lost("cell measurements", measurements_.dropped() - lost_before);
  if (republish_) {  // after a reload: every tile, at once, for readers that start empty
    progressed = true;
    republish_ = false;
  }
  if (by_input && !progressed) return;  // nothing new of a frame to tell
  const std::uint64_t batch_before = batch_id_;
  publishChangedTiles(progressed);
  if (layers_dirty_) publishLayers();
  if (writer_ && batch_id_ != batch_before) (void)writer_->markBatch(mark());
}

void UpdateStage::applySearchEpoch(const MsgHeader& h) {
  if (h.query_epoch != query_id_) return;
  if (adopt_checked_resets_) {  // after a reload C is as checkpointed: take the count
    checked_resets_ = h.search_epoch;
    adopt_checked_resets_ = false;
  } else if (h.search_epoch > checked_resets_) {
    // The mission found no goal left and reset the search (OneMap): C starts empty again, with
    // this frame, as in lockstep; the count rides on the frame (mission action -> sim -> frame).
    map_.resetChecked();
    checked_resets_ = h.search_epoch;
    layers_dirty_ = true;
  }
}

void UpdateStage::publishChangedTiles(bool progressed) {
  const GridGeometry& g = map_.grid();
  int changed = 0;
  for (int index : map_.allocatedTiles()) {
    if (published_version_[index] != map_.tileByIndex(index)->version) ++changed;
  }
  if (changed == 0 && !progressed) return;
  ++batch_id_;
  auto fill = [&](MapTileMsg& m) {
    m.header = last_header_;
    m.grid_size_x = g.size_x;
    m.grid_size_y = g.size_y;
    m.cell_size_m = g.cell_size_m;
    m.feature_dim = map_.featureDim();
    m.map_epoch = map_epoch_;
    m.batch_id = batch_id_;
    m.batch_size = changed;
  };
  if (changed == 0) {  // the frame changed no tile: a marker tells readers it is done
    Loan<MapTileMsg> msg = tiles_out_.loan();
    if (!msg) {
      lost("tile buffers (pool exhausted; batch marker)", 1);
      return;
    }
    fill(*msg);
    msg->tile_index = MapTileMsg::kBatchMarker;
    msg->tile.precision.clear();
    msg->tile.checked_precision.clear();
    msg->tile.obstacle.clear();
    msg->tile.cell_version.clear();
    msg->tile.features_f32.clear();
    msg->tile.features_f16.clear();
    tiles_out_.publish(std::move(msg));
    return;
  }
  for (int index : map_.allocatedTiles()) {
    const MapTile& tile = *map_.tileByIndex(index);
    if (published_version_[index] == tile.version) continue;
    Loan<MapTileMsg> msg = tiles_out_.loan();
    if (!msg) {
      // The rest goes out with the next batch; a reader acts on this one when that one starts.
      lost("tile buffers (pool exhausted; retried next tick)", 1);
      return;
    }
    fill(*msg);
    msg->tile_index = index;
    msg->tile = tile;  // vector assignment reuses the slot's capacity
    tiles_out_.publish(std::move(msg));
    published_version_[index] = tile.version;
  }
}

void UpdateStage::publishLayers() {
  Loan<LayersMsg> msg = layers_out_.loan();
  if (!msg) return;  // a reader still holds every buffer: retry next tick
  computeExplorationLayers(map_, msg->layers, layers_scratch_);
  msg->header = last_header_;
  msg->cell_size_m = map_.grid().cell_size_m;
  msg->map_epoch = map_epoch_;
  msg->query_id = query_id_;
  layers_out_.publish(std::move(msg));
  layers_dirty_ = false;
}

CheckpointMark UpdateStage::mark() const noexcept {
  CheckpointMark m;
  m.batch_id = batch_id_;
  m.meta = CheckpointMeta{last_source_seq_, map_epoch_, query_id_, batch_id_,
                          last_header_.source_stamp_ns};
  m.generation = map_.generation();
  return m;
}

Status UpdateStage::checkpoint() {
  if (!writer_) return Status::ok();
  return writer_->finish(mark(), 30'000);
}

void UpdateStage::stop() {
  if (!writer_) return;
  if (Status s = checkpoint(); !s) {
    spdlog::error("[{}] final checkpoint failed: {}", name(), s.message());
  } else {
    spdlog::info("[{}] checkpoint committed in {} (last frame {}, {} commits, {:.1f} MB written)",
                 name(), config_.checkpoint_path, last_source_seq_, writer_->commits(),
                 writer_->bytesWritten() / 1e6);
  }
  writer_->stop();
}

}  // namespace divnav::graph
