#include "divnav/graph/checkpoint_writer.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "divnav/runtime/clock.hpp"

namespace divnav::graph {

namespace {
bool shouldLog(std::uint64_t n) { return n <= 5 || n % 100 == 0; }
}  // namespace

CheckpointWriter::CheckpointWriter(CheckpointStore store, int tile_count, int commit_every)
    : store_(std::move(store)), commit_every_(commit_every < 1 ? 1 : commit_every) {
  latest_.resize(static_cast<std::size_t>(tile_count));
  dirty_.reserve(static_cast<std::size_t>(tile_count));
  in_dirty_.assign(static_cast<std::size_t>(tile_count), 0);
}

CheckpointWriter::~CheckpointWriter() { stop(); }

void CheckpointWriter::start() {
  if (thread_.joinable()) return;
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] { run(); });
}

void CheckpointWriter::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  wake_.notify();
  thread_.join();
}

bool CheckpointWriter::markBatch(const CheckpointMark& mark) noexcept {
  if (!marks_.tryPush(mark)) {
    dropped_marks_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  wake_.notify();  // after the push: the writer that wakes finds the mark
  return true;
}

Status CheckpointWriter::finish(const CheckpointMark& mark, std::int64_t timeout_ms) {
  CheckpointMark m = mark;
  m.flush = true;
  const std::uint64_t failures_before = failures();
  const std::int64_t deadline = runtime::monotonicNowNs() + timeout_ms * 1'000'000;
  while (!markBatch(m)) {  // the ring is full: the writer is behind; give it a moment
    if (runtime::monotonicNowNs() > deadline) {
      return {ErrorCode::kTimeout, "checkpoint writer: no room for the final mark"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  while (committedBatch() < m.batch_id) {
    if (failures() > failures_before) {
      return {ErrorCode::kIo, "checkpoint writer: the final commit failed (see the log)"};
    }
    if (runtime::monotonicNowNs() > deadline) {
      return {ErrorCode::kTimeout, "checkpoint writer: the final commit did not finish in time"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return Status::ok();
}

void CheckpointWriter::drainUpTo(std::uint64_t batch_id) {
  auto keep = [&](dataflow::MessageRef<dataflow::MapTileMsg> t) {
    if (t->isBatchMarker()) return;
    const int i = t->tile_index;
    if (i < 0 || static_cast<std::size_t>(i) >= latest_.size()) return;
    latest_[static_cast<std::size_t>(i)] = std::move(t);  // an older unwritten version is dropped
    if (in_dirty_[static_cast<std::size_t>(i)] == 0) {
      in_dirty_[static_cast<std::size_t>(i)] = 1;
      dirty_.push_back(i);
    }
  };
  if (carry_) {
    if (carry_->batch_id > batch_id) return;
    keep(std::move(carry_));
  }
  while (auto t = tiles_.take()) {
    if (t->batch_id > batch_id) {  // the next batch: its mark comes later
      carry_ = std::move(t);
      return;
    }
    keep(std::move(t));
  }
}

void CheckpointWriter::writeDirty() {
  std::size_t kept = 0;
  for (int i : dirty_) {
    dataflow::MessageRef<dataflow::MapTileMsg>& t = latest_[static_cast<std::size_t>(i)];
    if (Status s = store_.writeTile(t->tile, t->batch_id); !s) {
      const auto n = failures_.fetch_add(1, std::memory_order_relaxed) + 1;
      if (shouldLog(n)) {
        spdlog::error("[checkpoint] {} (#{}); the map goes on, the write is retried", s.message(),
                      n);
      }
      dirty_[kept++] = i;  // retried after the next mark
      continue;
    }
    t.reset();  // written: the message buffer goes back to its pool
    in_dirty_[static_cast<std::size_t>(i)] = 0;
  }
  dirty_.resize(kept);
  bytes_written_.store(store_.bytesWritten(), std::memory_order_relaxed);
}

void CheckpointWriter::run() {
  CheckpointMark last;
  for (;;) {
    const std::uint32_t seen = wake_.current();
    CheckpointMark m;
    while (marks_.tryPop(m)) {
      drainUpTo(m.batch_id);
      writeDirty();
      last = m;
      ++marks_since_commit_;
      if (!(m.flush || marks_since_commit_ >= commit_every_)) continue;
      if (!dirty_.empty()) continue;  // a tile of this state is not on disk: no index for it
      if (Status s = store_.commit(last.meta, last.generation); !s) {
        const auto n = failures_.fetch_add(1, std::memory_order_relaxed) + 1;
        if (shouldLog(n)) spdlog::error("[checkpoint] {} (#{})", s.message(), n);
        continue;
      }
      marks_since_commit_ = 0;
      commits_.fetch_add(1, std::memory_order_relaxed);
      // release: a reader of committedBatch() (acquire) sees the commit as done.
      committed_batch_.store(last.batch_id, std::memory_order_release);
    }
    // acquire: pairs with stop()'s release.
    if (stop_.load(std::memory_order_acquire)) break;
    (void)wake_.waitChangedUntilNs(seen, runtime::monotonicNowNs() + 200'000'000, &stop_);
  }
}

}  // namespace divnav::graph
