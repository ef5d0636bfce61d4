#include "divnav/runtime/host_clock.hpp"

#include <time.h>

#include <atomic>

#include "divnav/core/fnv1a.hpp"

namespace divnav::runtime {
namespace {

std::atomic<std::uint64_t> g_local_host{0};

std::int64_t read(clockid_t id) noexcept {
  timespec t{};
  ::clock_gettime(id, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

std::uint64_t hostIdOf(std::string_view name) noexcept {
  const std::uint64_t h = fnv1a64(name);
  return h == 0 ? 1 : h;
}

// relaxed: set once at process start, before any stage or bridge thread runs.
void setLocalHost(std::string_view name) noexcept {
  g_local_host.store(name.empty() ? 0 : hostIdOf(name), std::memory_order_relaxed);
}
std::uint64_t localHostId() noexcept { return g_local_host.load(std::memory_order_relaxed); }

std::int64_t wallNowNs() noexcept { return read(CLOCK_REALTIME); }

std::int64_t monotonicToWallNs(std::int64_t monotonic_ns) noexcept {
  const std::int64_t mono = read(CLOCK_MONOTONIC);
  const std::int64_t wall = read(CLOCK_REALTIME);
  return monotonic_ns + (wall - mono);
}

}  // namespace divnav::runtime
