#pragma once
/// @file map_checkpoint.hpp
/// An incremental, crash-safe checkpoint of a BeliefMap in a folder, so a restarted update stage
/// comes back with its map without rewriting the whole map at every checkpoint:
///
///   DIR/t<tile_index>_<batch>.tile   one file per written version of a tile
///   DIR/index                       which file of each tile belongs to the checkpoint, the map's
///                                   configuration, generation and stream position
///
/// A tile file is written under a temporary name and renamed, and is not part of the checkpoint
/// until an index naming it has been committed (index.tmp written, flushed, renamed over index).
/// A crash at any moment leaves the last committed index and every file it names on disk, so a
/// load always sees one consistent map: the one at the committed stream position. Files no
/// committed index names are deleted once they are superseded.
///
/// Formats (little-endian):
///   index: "DIVNAVCK" | u32 version 4 | i32 size_x, size_y | f64 cell_size_m | i32 feature_dim,
///          tile_size | u8 storage (0 f32, 1 f16) | u64 generation | u64 last_source_seq,
///          map_epoch, query_id, batch_id | i64 last_source_stamp_ns | u32 tile_count | per
///          tile: i32 tile_x, tile_y, u64 file_batch | u64 FNV-1a of everything before it.
///          Version 3 (no stamp) is still read.
///   tile:  "DIVNAVTL" | u32 version 1 | i32 tile_x, tile_y | u64 tile version |
///          f32[T*T] precision, checked, obstacle | features (f32 or u16) | u64 FNV-1a.

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/map/belief_map.hpp"

namespace divnav {

/// Where the map's owner was in its input stream when the checkpoint was taken, committed
/// atomically with the map: a restarted update stage skips measurements it had already fused.
struct CheckpointMeta {
  std::uint64_t last_source_seq = 0;  ///< Source sequence number of the last fused frame (0: none).
  std::uint64_t map_epoch = 0;
  std::uint64_t query_id = 0;  ///< Query whose searched map c_chk belongs to.
  std::uint64_t batch_id = 0;  ///< The last tile batch the checkpoint contains.
  /// Stamp (CLOCK_MONOTONIC ns) of the last fused frame: what is republished after a reload keeps
  /// its true age (0: not known, a version 3 checkpoint).
  std::int64_t last_source_stamp_ns = 0;
};

/// The writing side. NOT thread safe: one thread (the checkpoint writer) uses it. Writing a tile
/// and committing do not allocate after open() (buffers are sized there).
class CheckpointStore {
 public:
  /// Creates `dir` if needed and reads its committed index (if any), which must be for a map
  /// with `config` (kSizeMismatch otherwise: the operator decides, nothing is thrown away).
  /// A folder that cannot be created now (read-only or full file system) is not an error: the
  /// store opens without it (folderError() says why), each write fails with kIo until the folder
  /// can be made, and the first write that can make it does. A path that is a file is kIo.
  static Expected<CheckpointStore> open(const std::string& dir, const BeliefMapConfig& config);
  /// Why the folder does not exist yet ("" once it does).
  const std::string& folderError() const noexcept { return folder_error_; }

  /// Writes `tile` as the version of batch `batch_id` (not part of the checkpoint until the next
  /// commit). kIo if the folder is not writable or the disk is full (nothing committed changes).
  Status writeTile(const MapTile& tile, std::uint64_t batch_id);
  /// Makes the newest written version of every tile part of the checkpoint, with `meta` and the
  /// map `generation`; then deletes the files no index names any more.
  Status commit(const CheckpointMeta& meta, std::uint64_t generation);

  /// Whether `dir` holds a committed checkpoint.
  static bool exists(const std::string& dir);
  /// Loads the committed checkpoint of `dir` into `map` (same grid, feature dim, tile size and
  /// storage, else kSizeMismatch). On any error (kIo, kParse: a corrupt or truncated file) `map`
  /// is unchanged.
  static Status load(const std::string& dir, BeliefMap& map, CheckpointMeta* meta = nullptr);

  const std::string& dir() const noexcept { return dir_; }
  std::uint64_t bytesWritten() const noexcept { return bytes_written_; }

 private:
  CheckpointStore() = default;
  const char* tilePath(int tile_index, std::uint64_t batch);
  Status writeFile(const char* final_path, const std::vector<std::uint8_t>& bytes, bool sync);

  std::string dir_;
  BeliefMapConfig config_;
  int tiles_x_ = 0;
  std::vector<std::uint64_t>
      committed_;                       ///< Per tile index: batch of the committed file (0: none).
  std::vector<std::uint64_t> written_;  ///< Per tile index: batch of the newest file written.
  std::vector<std::uint8_t> buffer_;    ///< One file's bytes (sized for the largest).
  std::vector<char> path_;              ///< Scratch for file names.
  std::vector<char> tmp_path_;
  std::uint64_t bytes_written_ = 0;
  std::string folder_error_;  ///< Set while the folder could not be created.
};

}  // namespace divnav
