#pragma once
/// @file map_checkpoint.hpp
/// Saving and loading a BeliefMap to one binary file, so a restarted update stage comes back with
/// its map. Format (little-endian, version 1):
///   "DIVNAVMP" | u32 version | i32 size_x, size_y | f64 cell_size_m | i32 feature_dim, tile_size |
///   u8 storage (0 f32, 1 f16) | u64 generation |
///   (version >= 2) u64 last_source_seq, map_epoch, query_id |  u32 tile_count |
///   per tile: i32 tile_x, tile_y | f32[T*T] precision, checked, obstacle | features (f32 or u16) |
///   u64 FNV-1a hash of everything before it.
/// save() writes to PATH.tmp and renames it over PATH (a crash mid-save leaves the old file).

#include <cstdint>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/map/belief_map.hpp"

namespace divnav {

/// Where the map's owner was in its input stream when the checkpoint was taken, saved atomically
/// with the map: a restarted update stage skips measurements it had already fused.
struct CheckpointMeta {
  std::uint64_t last_source_seq = 0;  ///< Source sequence number of the last fused frame (0: none).
  std::uint64_t map_epoch = 0;
  std::uint64_t query_id = 0;  ///< Query whose searched map c_chk belongs to.
};

Status saveMapCheckpoint(const BeliefMap& map, const std::string& path,
                         const CheckpointMeta& meta = {});

/// Loads a checkpoint into `map`, which must have the same grid, feature dim, tile size and storage
/// (kSizeMismatch otherwise). On any error (kIo, kParse, hash mismatch) `map` is unchanged.
/// `meta` (optional) receives the stored CheckpointMeta (zeros for a version-1 file).
Status loadMapCheckpoint(const std::string& path, BeliefMap& map, CheckpointMeta* meta = nullptr);

}  // namespace divnav
