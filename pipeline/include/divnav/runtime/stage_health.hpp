#pragma once
/// @file stage_health.hpp
/// Health counters of one stage: ticks, overruns and skipped ticks, inputs dropped / lost /
/// rejected / used stale, deadline misses, and the distributions of tick duration and input age.

#include <atomic>
#include <cstdint>

#include "divnav/runtime/latency_histogram.hpp"

namespace divnav::runtime {

/// A consistent-enough copy of the counters (each field read atomically, not all together).
struct StageHealthSnapshot {
  std::int64_t period_ns = 0;
  std::uint64_t ticks = 0;
  std::int64_t last_processing_ns = 0;
  std::int64_t max_processing_ns = 0;
  std::uint64_t overruns = 0;         ///< ticks whose work took longer than the period
  std::uint64_t skipped = 0;          ///< fixed-rate grid points not run (work ran past them)
  std::uint64_t dropped = 0;          ///< inputs replaced by newer ones before the worker took them
  std::uint64_t lost = 0;             ///< inputs lost (a full queue, an exhausted buffer pool)
  std::uint64_t rejected = 0;         ///< inputs refused by validation
  std::uint64_t stale = 0;            ///< inputs used although older than the stage's age bound
  std::uint64_t deadline_missed = 0;  ///< transport deadline misses (bridge entries)
  std::uint64_t last_source_seq = 0;
  std::int64_t tick_p50_ns = 0;  ///< tick duration (work of one tick), histogram estimate
  std::int64_t tick_p99_ns = 0;
  std::uint64_t age_count = 0;  ///< inputs whose age was recorded
  std::int64_t age_p50_ns = 0;  ///< input age: now - the source frame's stamp, when used
  std::int64_t age_p99_ns = 0;
};

/// Counters written from the stage's threads and read by its health publisher. Every counter is a
/// relaxed atomic: they are statistics, nothing else is published through them, so no ordering is
/// needed; atomicity only avoids torn values and data races. Thread safe; recordTick and
/// recordInputAge from one thread each (the histograms have one writer).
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
    tick_ns_.record(processing_ns);
  }
  /// The age of an input the stage acted on (worker thread).
  void recordInputAge(std::int64_t age_ns) noexcept { age_ns_.record(age_ns); }
  void addOverruns(std::uint64_t n) noexcept { overruns_.fetch_add(n, std::memory_order_relaxed); }
  void addSkipped(std::uint64_t n) noexcept { skipped_.fetch_add(n, std::memory_order_relaxed); }
  void addDropped(std::uint64_t n) noexcept { dropped_.fetch_add(n, std::memory_order_relaxed); }
  void addLost(std::uint64_t n) noexcept { lost_.fetch_add(n, std::memory_order_relaxed); }
  void addRejected(std::uint64_t n) noexcept { rejected_.fetch_add(n, std::memory_order_relaxed); }
  void addStale(std::uint64_t n) noexcept { stale_.fetch_add(n, std::memory_order_relaxed); }
  void addDeadlineMissed(std::uint64_t n) noexcept {
    deadline_missed_.fetch_add(n, std::memory_order_relaxed);
  }
  std::uint64_t lastSourceSeq() const noexcept {
    return last_source_seq_.load(std::memory_order_relaxed);
  }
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
    s.skipped = skipped_.load(std::memory_order_relaxed);
    s.dropped = dropped_.load(std::memory_order_relaxed);
    s.lost = lost_.load(std::memory_order_relaxed);
    s.rejected = rejected_.load(std::memory_order_relaxed);
    s.stale = stale_.load(std::memory_order_relaxed);
    s.deadline_missed = deadline_missed_.load(std::memory_order_relaxed);
    s.last_source_seq = last_source_seq_.load(std::memory_order_relaxed);
    s.tick_p50_ns = tick_ns_.quantileNs(0.5);
    s.tick_p99_ns = tick_ns_.quantileNs(0.99);
    s.age_count = age_ns_.count();
    s.age_p50_ns = age_ns_.quantileNs(0.5);
    s.age_p99_ns = age_ns_.quantileNs(0.99);
    return s;
  }

 private:
  std::atomic<std::int64_t> period_ns_{0};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::int64_t> last_processing_ns_{0};
  std::atomic<std::int64_t> max_processing_ns_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> skipped_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> stale_{0};
  std::atomic<std::uint64_t> deadline_missed_{0};
  std::atomic<std::uint64_t> last_source_seq_{0};
  LatencyHistogram tick_ns_;
  LatencyHistogram age_ns_;
};

}  // namespace divnav::runtime
