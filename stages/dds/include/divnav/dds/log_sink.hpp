#pragma once
/// @file log_sink.hpp
/// Cyclone's own log lines (warnings, errors) with a per-call-site rate limit. A cut network
/// link makes Cyclone log every failed send (one line per peer port, every heartbeat: thousands
/// in a 5 s partition), which floods a terminal or the journal and hides everything else. The
/// sink prints the first kBurst lines of each call site as Cyclone would (to stderr), then at
/// most one per kQuietNs with how many were held back.

#include <cstdint>

namespace divnav::dds {

inline constexpr std::uint64_t kLogBurst = 3;
inline constexpr std::int64_t kLogQuietNs = 10'000'000'000;

/// Installs the sink for this process (once; idempotent, thread-safe). Domain::create calls it.
void installRateLimitedCycloneLog();

/// For tests: how many lines a call site printed and held back so far.
struct CycloneLogCounts {
  std::uint64_t printed = 0;
  std::uint64_t held = 0;
};
CycloneLogCounts cycloneLogCounts();

/// The rate limit itself: whether a line of call site `site` seen at `now_ns` is printed; if
/// so, `held_before` is how many of that site were held back since it last printed.
bool rateLimitAllows(std::uint64_t site, std::int64_t now_ns, std::uint64_t* held_before);

}  // namespace divnav::dds
