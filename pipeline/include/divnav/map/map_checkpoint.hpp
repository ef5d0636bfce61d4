#pragma once
/// @file map_checkpoint.hpp
/// Saving and loading a BeliefMap to one binary file, so a restarted update stage comes back with
/// its map. Format (little-endian, version 1):
///   "DIVNAVMP" | u32 version | i32 size_x, size_y | f64 cell_size_m | i32 feature_dim, tile_size |
///   u8 storage (0 f32, 1 f16) | u64 generation | u32 tile_count |
///   per tile: i32 tile_x, tile_y | f32[T*T] precision, checked, obstacle | features (f32 or u16) |
///   u64 FNV-1a hash of everything before it.
/// save() writes to PATH.tmp and renames it over PATH (a crash mid-save leaves the old file).

#include <string>

#include "divnav/core/status.hpp"
#include "divnav/map/belief_map.hpp"

namespace divnav {

Status saveMapCheckpoint(const BeliefMap& map, const std::string& path);

/// Loads a checkpoint into `map`, which must have the same grid, feature dim, tile size and storage
/// (kSizeMismatch otherwise). On any error (kIo, kParse, hash mismatch) `map` is unchanged.
Status loadMapCheckpoint(const std::string& path, BeliefMap& map);

}  // namespace divnav
