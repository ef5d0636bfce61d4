#include "divnav/runtime/latency_histogram.hpp"

#include <bit>
#include <cmath>

namespace divnav::runtime {

int LatencyHistogram::bucketOf(std::int64_t ns) noexcept {
  if (ns < (std::int64_t{1} << kMinExponent)) return 0;
  const auto v = static_cast<std::uint64_t>(ns);
  const int e = std::bit_width(v) - 1;  // 2^e <= v < 2^(e+1)
  if (e >= kMaxExponent) return kBuckets - 1;
  const int sub = static_cast<int>((v >> (e - 3)) & (kSubBuckets - 1));
  return 1 + (e - kMinExponent) * kSubBuckets + sub;
}

std::int64_t LatencyHistogram::upperEdgeNs(int b) noexcept {
  if (b <= 0) return std::int64_t{1} << kMinExponent;
  if (b >= kBuckets - 1) return std::int64_t{1} << kMaxExponent;
  const int e = kMinExponent + (b - 1) / kSubBuckets;
  const int sub = (b - 1) % kSubBuckets;
  // Bucket covers [2^e (1 + sub/8), 2^e (1 + (sub+1)/8)).
  return (std::int64_t{1} << e) + (static_cast<std::int64_t>(sub + 1) << (e - 3));
}

std::int64_t LatencyHistogram::quantileNs(double q) const noexcept {
  std::array<std::uint32_t, kBuckets> c{};
  std::uint64_t n = 0;
  for (int b = 0; b < kBuckets; ++b) {
    c[static_cast<std::size_t>(b)] =
        counts_[static_cast<std::size_t>(b)].load(std::memory_order_relaxed);
    n += c[static_cast<std::size_t>(b)];
  }
  if (n == 0) return 0;
  const double clamped = q <= 0.0 ? 0.0 : (q > 1.0 ? 1.0 : q);
  const auto rank = static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(n)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += c[static_cast<std::size_t>(b)];
    if (seen >= rank && seen > 0) return upperEdgeNs(b);
  }
  return upperEdgeNs(kBuckets - 1);
}

}  // namespace divnav::runtime
