#include "divnav/runtime/clock.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <thread>

#include "divnav/runtime/wake_signal.hpp"

namespace divnav::runtime {

std::int64_t monotonicNowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace {
bool stopRequested(const std::atomic<bool>* stop) {
  // relaxed: the flag carries no data; a late observation only delays the stop by one slice.
  return stop != nullptr && stop->load(std::memory_order_relaxed);
}
}  // namespace

std::int64_t SteadyClock::nowNs() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool SteadyClock::sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) {
  for (;;) {
    if (stopRequested(stop)) return false;
    const std::int64_t now = nowNs();
    if (now >= t_ns) return true;
    const std::int64_t slice = std::min<std::int64_t>(t_ns - now, kStopPollNs);
    std::this_thread::sleep_for(std::chrono::nanoseconds(slice));
  }
}

bool SteadyClock::waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                                    const std::atomic<bool>* stop) {
  // SteadyClock is CLOCK_MONOTONIC (libstdc++'s steady_clock), the signal's time line.
  (void)signal.waitChangedUntilNs(seen, t_ns, stop);
  return !stopRequested(stop);
}

std::int64_t ManualClock::nowNs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return now_ns_;
}

bool ManualClock::sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) {
  std::unique_lock<std::mutex> lock(mutex_);
  ++sleepers_;
  cv_.notify_all();  // a test may wait for sleepers() to rise
  cv_.wait(lock, [&] { return now_ns_ >= t_ns || stopRequested(stop); });
  --sleepers_;
  return now_ns_ >= t_ns || !stopRequested(stop);
}

bool ManualClock::waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                                    const std::atomic<bool>* stop) {
  std::unique_lock<std::mutex> lock(mutex_);
  ++sleepers_;
  cv_.notify_all();
  while (now_ns_ < t_ns && !stopRequested(stop) && signal.current() == seen) {
    cv_.wait_for(lock, std::chrono::milliseconds(1));
  }
  --sleepers_;
  return !stopRequested(stop);
}

void ManualClock::advanceNs(std::int64_t delta_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (delta_ns > 0) now_ns_ += delta_ns;
  }
  cv_.notify_all();
}

void ManualClock::setNs(std::int64_t t_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    now_ns_ = std::max(now_ns_, t_ns);
  }
  cv_.notify_all();
}

void ManualClock::wakeAll() {
  // Taking the mutex orders this wake-up after any sleeper that is between checking its stop flag
  // and blocking (it holds the mutex then), so the notification cannot be lost.
  { std::lock_guard<std::mutex> lock(mutex_); }
  cv_.notify_all();
}

int ManualClock::sleepers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sleepers_;
}

std::int64_t SimulatedClock::nowNs() const {
  // relaxed: the value itself is the only shared data.
  return now_ns_.load(std::memory_order_relaxed);
}

bool SimulatedClock::sleepUntilNs(std::int64_t t_ns, const std::atomic<bool>* stop) {
  if (stopRequested(stop)) return false;
  std::int64_t now = now_ns_.load(std::memory_order_relaxed);
  // Monotonic jump: never move backwards even if another thread advanced meanwhile.
  while (now < t_ns && !now_ns_.compare_exchange_weak(now, t_ns, std::memory_order_relaxed)) {
  }
  return true;
}

bool SimulatedClock::waitSignalUntilNs(WakeSignal& signal, std::uint32_t seen, std::int64_t t_ns,
                                       const std::atomic<bool>* stop) {
  if (signal.current() != seen) return !stopRequested(stop);
  return sleepUntilNs(t_ns, stop);
}

void SimulatedClock::advanceNs(std::int64_t delta_ns) {
  if (delta_ns > 0) now_ns_.fetch_add(delta_ns, std::memory_order_relaxed);
}

}  // namespace divnav::runtime
