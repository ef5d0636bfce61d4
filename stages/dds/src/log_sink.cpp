#include "divnav/dds/log_sink.hpp"

#include <dds/dds.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <string_view>

#include "divnav/core/fnv1a.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::dds {

namespace {

// One slot per call site (hashed; two sites sharing a slot share a limit: harmless).
struct Slot {
  std::atomic<std::uint64_t> seen{0};
  std::atomic<std::uint64_t> held{0};
  std::atomic<std::int64_t> last_ns{0};
};
std::array<Slot, 128> g_slots;
std::atomic<std::uint64_t> g_printed{0}, g_held{0};

void sink(void*, const dds_log_data_t* d) {
  if (d == nullptr || d->message == nullptr) return;
  std::uint64_t site = fnv1a64(std::string_view(d->file ? d->file : ""));
  site ^= static_cast<std::uint64_t>(d->line) * 0x9e3779b97f4a7c15ULL;
  std::uint64_t held = 0;
  if (!rateLimitAllows(site, runtime::monotonicNowNs(), &held)) return;
  // The message as Cyclone's default sink writes it (its own header included).
  std::fwrite(d->message, 1, d->size, stderr);
  if (d->size == 0 || d->message[d->size - 1] != '\n') std::fputc('\n', stderr);
  if (held > 0) {
    std::fprintf(stderr,
                 "(divnav: %llu more like the line above from %s:%u held back; at most one per "
                 "%lld s is printed)\n",
                 static_cast<unsigned long long>(held), d->file ? d->file : "?", d->line,
                 static_cast<long long>(kLogQuietNs / 1'000'000'000));
  }
  std::fflush(stderr);
}

}  // namespace

bool rateLimitAllows(std::uint64_t site, std::int64_t now_ns, std::uint64_t* held_before) {
  Slot& s = g_slots[site % g_slots.size()];
  const std::uint64_t n = s.seen.fetch_add(1, std::memory_order_relaxed) + 1;
  std::int64_t last = s.last_ns.load(std::memory_order_relaxed);
  const bool burst = n <= kLogBurst;
  const bool quiet_over = now_ns - last >= kLogQuietNs;
  if ((burst || quiet_over) &&
      s.last_ns.compare_exchange_strong(last, now_ns, std::memory_order_relaxed)) {
    if (held_before) *held_before = s.held.exchange(0, std::memory_order_relaxed);
    g_printed.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  s.held.fetch_add(1, std::memory_order_relaxed);
  g_held.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void installRateLimitedCycloneLog() {
  static std::once_flag once;
  std::call_once(once, [] { dds_set_log_sink(&sink, nullptr); });
}

CycloneLogCounts cycloneLogCounts() {
  return {g_printed.load(std::memory_order_relaxed), g_held.load(std::memory_order_relaxed)};
}

}  // namespace divnav::dds
