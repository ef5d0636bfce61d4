#include "divnav/runtime/wake_signal.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <ctime>

#include "divnav/runtime/clock.hpp"

namespace divnav::runtime {

namespace {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "the futex word must be a plain lock-free 32-bit integer");

constexpr std::int64_t kStopPollNs = 20'000'000;  // 20 ms, as SteadyClock

std::uint32_t* word(std::atomic<std::uint32_t>& a) noexcept {
  return reinterpret_cast<std::uint32_t*>(&a);
}

}  // namespace

void WakeSignal::notify() noexcept {
  count_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) != 0) {
    ::syscall(SYS_futex, word(count_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
  }
}

bool WakeSignal::waitChangedUntilNs(std::uint32_t seen, std::int64_t deadline_ns,
                                    const std::atomic<bool>* stop) noexcept {
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  bool changed = false;
  for (;;) {
    if (count_.load(std::memory_order_seq_cst) != seen) {  // seq_cst: the Dekker pair (header)
      changed = true;
      break;
    }
    // relaxed: the stop flag carries no data (as in clock.cpp).
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    const std::int64_t now = monotonicNowNs();
    if (now >= deadline_ns) break;
    const std::int64_t slice = std::min(deadline_ns - now, kStopPollNs);
    timespec ts{static_cast<time_t>(slice / 1'000'000'000),
                static_cast<long>(slice % 1'000'000'000)};
    // Returns at once (EAGAIN) if count_ is no longer `seen`; spurious wake-ups re-loop.
    ::syscall(SYS_futex, word(count_), FUTEX_WAIT_PRIVATE, seen, &ts, nullptr, 0);
  }
  sleepers_.fetch_sub(1, std::memory_order_seq_cst);
  return changed;  // the seq_cst load that saw the change also acquired the producers' writes
}

}  // namespace divnav::runtime
