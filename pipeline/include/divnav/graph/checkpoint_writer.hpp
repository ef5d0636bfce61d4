#pragma once
/// @file checkpoint_writer.hpp
/// Writes the update stage's checkpoint on a thread of its own, so a tick never waits for the
/// disk. It reads the tiles the update stage publishes (the same reference-counted messages the
/// query stage gets: no copy of the map) and, when the stage marks a batch complete, writes the
/// tiles changed since (one file each, the newest version only if it fell behind) and commits
/// the index every `commit_every` batches (map/map_checkpoint.hpp: crash-safe). A failing disk
/// (full, read-only) is counted and logged; the stage and the map go on, and the next commit
/// retries.
///
/// Thread safety: markBatch() and requestFlush() from the update stage's tick thread (one
/// producer); the rest of the work on the writer's own thread; counters from any thread.

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "divnav/dataflow/map_tile_msg.hpp"
#include "divnav/dataflow/topic.hpp"
#include "divnav/map/map_checkpoint.hpp"
#include "divnav/runtime/spsc_ring.hpp"
#include "divnav/runtime/wake_signal.hpp"

namespace divnav::graph {

/// A batch of tiles the update stage has published completely, with the stream position it
/// stands for.
struct CheckpointMark {
  std::uint64_t batch_id = 0;
  CheckpointMeta meta;
  std::uint64_t generation = 0;
  bool flush = false;  ///< Commit now, whatever commit_every says (stop, explicit checkpoint).
};

class CheckpointWriter {
 public:
  /// `tiles`: a queue subscription to the map_tiles topic whose mailbox notifies wake().
  CheckpointWriter(CheckpointStore store, int tile_count, int commit_every);
  ~CheckpointWriter();  ///< Stops (without a final commit: call finish() first).
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  /// Set-up: the signal the tile subscription and markBatch() notify.
  runtime::WakeSignal& wake() noexcept { return wake_; }
  void setInput(dataflow::Subscription<dataflow::MapTileMsg> tiles) { tiles_ = tiles; }
  void start();

  /// Tick thread: every tile of `mark.batch_id` (and before) has been published. Never blocks;
  /// false (counted) if the writer is more than its ring behind.
  bool markBatch(const CheckpointMark& mark) noexcept;
  /// Tick thread (stop, tests): marks `mark` with flush and waits up to timeout_ms for its
  /// commit. The last error if it failed or timed out.
  Status finish(const CheckpointMark& mark, std::int64_t timeout_ms);
  /// Stops the thread (what is queued and not committed is lost; finish() commits it first).
  void stop();

  std::uint64_t commits() const noexcept { return commits_.load(std::memory_order_relaxed); }
  std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }
  /// Batch of the last successful commit (acquire: the index is on disk when this returns it).
  std::uint64_t committedBatch() const noexcept {
    return committed_batch_.load(std::memory_order_acquire);
  }
  std::uint64_t bytesWritten() const noexcept {
    return bytes_written_.load(std::memory_order_relaxed);
  }

 private:
  void run();
  void drainUpTo(std::uint64_t batch_id);
  void writeDirty();

  CheckpointStore store_;
  int commit_every_;
  runtime::WakeSignal wake_;
  dataflow::Subscription<dataflow::MapTileMsg> tiles_;
  runtime::SpscRing<CheckpointMark, 256> marks_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  // Writer thread only:
  std::vector<dataflow::MessageRef<dataflow::MapTileMsg>> latest_;  ///< Per tile index.
  std::vector<int> dirty_;  ///< Tile indices with an unwritten version in latest_.
  std::vector<std::uint8_t> in_dirty_;
  dataflow::MessageRef<dataflow::MapTileMsg> carry_;  ///< First tile of a batch not yet marked.
  int marks_since_commit_ = 0;
  // Any thread (relaxed statistics; committed_batch_ publishes the commit).
  std::atomic<std::uint64_t> commits_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::atomic<std::uint64_t> committed_batch_{0};
  std::atomic<std::uint64_t> dropped_marks_{0};
  std::atomic<std::uint64_t> bytes_written_{0};
};

}  // namespace divnav::graph
