#pragma once
/// @file latency_histogram.hpp
/// A fixed-size histogram of durations (ns) for health figures: p50 / p99 without storing
/// samples or allocating. Buckets are log-spaced, 8 per octave (each bucket spans 2^(1/8), about
/// 9 %), from 1 us to 2^40 ns (~18 min); values below 1 us fall in bucket 0, above the range in
/// the last. Percentiles are reported as the upper edge of their bucket (never understated).
/// Exact figures come from the benchmarks (bench/), not from here.

#include <array>
#include <atomic>
#include <cstdint>

namespace divnav::runtime {

class LatencyHistogram {
 public:
  static constexpr int kSubBuckets = 8;
  static constexpr int kMinExponent = 10;  ///< 2^10 ns ~ 1 us
  static constexpr int kMaxExponent = 40;
  static constexpr int kBuckets = (kMaxExponent - kMinExponent) * kSubBuckets + 2;

  /// Bucket of a value (pure; exposed for tests).
  static int bucketOf(std::int64_t ns) noexcept;
  /// Upper edge of bucket `b` in ns (the value a percentile in that bucket reports).
  static std::int64_t upperEdgeNs(int b) noexcept;

  /// One writer thread. Counters are relaxed atomics: they are statistics read by another
  /// thread (the health publisher); no other data is published through them.
  void record(std::int64_t ns) noexcept {
    const int b = bucketOf(ns);
    counts_[static_cast<std::size_t>(b)].fetch_add(1, std::memory_order_relaxed);
    total_.fetch_add(1, std::memory_order_relaxed);
  }

  std::uint64_t count() const noexcept { return total_.load(std::memory_order_relaxed); }
  /// The q-quantile (0 < q <= 1) as a bucket's upper edge; 0 if empty. Any thread; the counts
  /// are read one by one, so a concurrent record may or may not be included.
  std::int64_t quantileNs(double q) const noexcept;

 private:
  std::array<std::atomic<std::uint32_t>, kBuckets> counts_{};
  std::atomic<std::uint64_t> total_{0};
};

}  // namespace divnav::runtime
