#pragma once
/// @file stage_health.hpp
/// Health counters of one stage: period, processing time, overruns, dropped and rejected inputs.

#include <atomic>
#include <cstdint>

namespace divnav::runtime {

/// A consistent-enough copy of the counters (each field read atomically, not all together).
struct StageHealthSnapshot {
  std::int64_t period_ns = 0;
  std::uint64_t ticks = 0;
  std::int64_t last_processing_ns = 0;
  std::int64_t max_processing_ns = 0;
  std::uint64_t overruns = 0;  ///< ticks skipped because work ran past them
  std::uint64_t dropped = 0;   ///< inputs overwritten before the worker took them
  std::uint64_t rejected = 0;  ///< inputs refused by validation
  std::uint64_t last_source_seq = 0;
};

/// Counters written from the stage's threads and read by its health publisher. Every counter is a
/// relaxed atomic: they are statistics, nothing else is published through them, so no ordering is
/// needed; atomicity only avoids torn values and data races. Thread safe.
class StageHealth {
 public:
  void setPeriodNs(std::int64_t period_ns) noexcept {
    period_ns_.store(period_ns, std::memory_order_relaxed);
  }
  /// One tick finished after processing_ns of work. Worker thread (max is single-writer).
  void recordTick(std::int64_t processing_ns) noexcept {
    ticks_.fetch_add(1, std::memory_order_relaxed);
    last_processing_ns_.store(processing_ns, std::memory_order_relaxed);
    if (processing_ns > max_processing_ns_.load(std::memory_order_relaxed)) {
      max_processing_ns_.store(processing_ns, std::memory_order_relaxed);
    }
  }
  void addOverruns(std::uint64_t n) noexcept { overruns_.fetch_add(n, std::memory_order_relaxed); }
  void addDropped(std::uint64_t n) noexcept { dropped_.fetch_add(n, std::memory_order_relaxed); }
  void addRejected(std::uint64_t n) noexcept { rejected_.fetch_add(n, std::memory_order_relaxed); }
  void setLastSourceSeq(std::uint64_t seq) noexcept {
    last_source_seq_.store(seq, std::memory_order_relaxed);
  }

  StageHealthSnapshot snapshot() const noexcept {
    StageHealthSnapshot s;
    s.period_ns = period_ns_.load(std::memory_order_relaxed);
    s.ticks = ticks_.load(std::memory_order_relaxed);
    s.last_processing_ns = last_processing_ns_.load(std::memory_order_relaxed);
    s.max_processing_ns = max_processing_ns_.load(std::memory_order_relaxed);
    s.overruns = overruns_.load(std::memory_order_relaxed);
    s.dropped = dropped_.load(std::memory_order_relaxed);
    s.rejected = rejected_.load(std::memory_order_relaxed);
    s.last_source_seq = last_source_seq_.load(std::memory_order_relaxed);
    return s;
  }

 private:
  std::atomic<std::int64_t> period_ns_{0};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::int64_t> last_processing_ns_{0};
  std::atomic<std::int64_t> max_processing_ns_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> last_source_seq_{0};
};

}  // namespace divnav::runtime
