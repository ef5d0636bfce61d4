#include "divnav/graph/update_stage.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "divnav/dataflow/topics.hpp"
#include "divnav/map/map_checkpoint.hpp"

namespace divnav::graph {

using namespace dataflow;

UpdateStage::UpdateStage(std::string name, const UpdateStageConfig& config, BeliefMap map)
    : Stage(std::move(name)), config_(config), map_(std::move(map)) {
  published_version_.assign(static_cast<std::size_t>(map_.tilesX()) * map_.tilesY(), 0);
}

Expected<std::unique_ptr<UpdateStage>> UpdateStage::create(std::string name,
                                                           const UpdateStageConfig& config) {
  auto map = BeliefMap::create(config.map);
  if (!map) return map.status();
  return std::make_unique<UpdateStage>(std::move(name), config, std::move(*map));
}

Status UpdateStage::connect(Bus& bus) {
  if (Status s = bus.subscribe(measurements_, topics::kCellMeasurements, Delivery::kQueue); !s) {
    return s;
  }
  if (Status s = bus.subscribe(queries_, topics::kQuerySet, Delivery::kLatest); !s) return s;
  if (Status s = bus.subscribe(mission_, topics::kMissionStatus, Delivery::kLatest); !s) return s;
  // A reload publishes every tile at once: allow that many in flight.
  const std::size_t tiles = std::min<std::size_t>(published_version_.size() + 16, kQueueCapacity);
  if (Status s = bus.advertise(tiles_out_, topics::kMapTiles, name(), tiles); !s) return s;
  return bus.advertise(layers_out_, topics::kLayers, name());
}

Status UpdateStage::start() {
  if (config_.checkpoint_path.empty() || !std::filesystem::exists(config_.checkpoint_path)) {
    return Status::ok();
  }
  CheckpointMeta meta;
  if (Status s = loadMapCheckpoint(config_.checkpoint_path, map_, &meta); !s) return s;
  last_source_seq_ = meta.last_source_seq;
  map_epoch_ = meta.map_epoch;
  query_id_ = meta.query_id;
  checkpointed_generation_ = map_.generation();
  adopt_checked_resets_ = true;  // C came back as it was: the next status gives the count
  last_header_.source_seq = last_source_seq_;
  std::fill(published_version_.begin(), published_version_.end(), 0);
  spdlog::info("[{}] reloaded {} ({} tiles, last fused frame {}, query {})", name(),
               config_.checkpoint_path, map_.allocatedTiles().size(), last_source_seq_, query_id_);
  return Status::ok();
}

void UpdateStage::tick(const TickContext&) {
  ++ticks_;
  if (auto q = queries_.take()) {
    if (q->query_id > query_id_) {
      map_.resetChecked();  // a new query: the searched map C starts empty
      query_id_ = q->query_id;
      checked_resets_ = 0;
      layers_dirty_ = true;
    }
  }
  if (auto st = mission_.take(); st && st->query_id == query_id_) {
    // The mission found no goal left and asked for C to be reset (OneMap), once per count.
    if (adopt_checked_resets_) {
      checked_resets_ = st->checked_resets;
      adopt_checked_resets_ = false;
    } else if (st->checked_resets > checked_resets_) {
      map_.resetChecked();
      checked_resets_ = st->checked_resets;
      layers_dirty_ = true;
    }
  }
  const std::uint64_t lost_before = measurements_.dropped();
  while (auto m = measurements_.take()) {
    const std::uint64_t seq = m->header.source_seq;
    if (seq != 0 && seq <= last_source_seq_) {
      ++replayed_skipped_;  // already in the map (replayed after a restart)
      continue;
    }
    const GridGeometry& g = map_.grid();
    if (m->grid_size_x != g.size_x || m->grid_size_y != g.size_y ||
        m->cell_size_m != g.cell_size_m) {
      reject("measurements " + std::to_string(seq),
             Status(ErrorCode::kSizeMismatch, "made for another grid"));
      continue;
    }
    if (Status s = map_.integrate(m->cells); !s) {
      reject("measurements " + std::to_string(seq), s);
      continue;
    }
    if (frames_fused_ == 0 && last_source_seq_ == 0 && config_.footprint_bonus > 0.0f) {
      (void)map_.addFootprintBonus(m->cells.camera_x_m, m->cells.camera_y_m,
                                   config_.footprint_half_size_m, config_.footprint_bonus);
    }
    ++frames_fused_;
    last_source_seq_ = seq;
    last_header_ = m->header;
    layers_dirty_ = true;
    health().setLastSourceSeq(seq);
  }
  lost("cell measurements", measurements_.dropped() - lost_before);
  publishChangedTiles();
  if (layers_dirty_) publishLayers();
  if (!config_.checkpoint_path.empty() && config_.checkpoint_every_ticks > 0 &&
      ticks_ % static_cast<std::uint64_t>(config_.checkpoint_every_ticks) == 0 &&
      map_.generation() != checkpointed_generation_) {
    if (Status s = checkpoint(); !s)
      spdlog::error("[{}] checkpoint failed: {}", name(), s.message());
  }
}

void UpdateStage::publishChangedTiles() {
  const GridGeometry& g = map_.grid();
  for (int index : map_.allocatedTiles()) {
    const MapTile& tile = *map_.tileByIndex(index);
    if (published_version_[index] == tile.version) continue;
    Loan<MapTileMsg> msg = tiles_out_.loan();
    if (!msg) {
      lost("tile buffers (pool exhausted; retried next tick)", 1);
      return;
    }
    msg->header = last_header_;
    msg->tile_index = index;
    msg->grid_size_x = g.size_x;
    msg->grid_size_y = g.size_y;
    msg->cell_size_m = g.cell_size_m;
    msg->feature_dim = map_.featureDim();
    msg->map_epoch = map_epoch_;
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

Status UpdateStage::checkpoint() {
  if (config_.checkpoint_path.empty()) return Status::ok();
  CheckpointMeta meta{last_source_seq_, map_epoch_, query_id_};
  if (Status s = saveMapCheckpoint(map_, config_.checkpoint_path, meta); !s) return s;
  checkpointed_generation_ = map_.generation();
  return Status::ok();
}

void UpdateStage::stop() {
  if (!config_.checkpoint_path.empty() && map_.generation() != checkpointed_generation_) {
    if (Status s = checkpoint(); !s) {
      spdlog::error("[{}] final checkpoint failed: {}", name(), s.message());
    } else {
      spdlog::info("[{}] checkpoint saved to {} (last frame {})", name(), config_.checkpoint_path,
                   last_source_seq_);
    }
  }
}

}  // namespace divnav::graph
