#pragma once
// Private to divnav_graph: the worker thread of the asynchronous stages (decompose, validate).
// The tick thread hands jobs over through one lock-free SPSC ring and takes finished results from
// another; it never blocks. The worker sleeps on an atomic counter (C++20 wait/notify) while there
// is no job.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <utility>

#include "divnav/runtime/spsc_ring.hpp"
#include "divnav/runtime/wake_signal.hpp"

namespace divnav::graph::detail {

template <typename Job, typename Result, std::size_t Capacity>
class AsyncWorker {
 public:
  using Fn = std::function<Result(Job&)>;

  AsyncWorker() = default;
  AsyncWorker(const AsyncWorker&) = delete;
  AsyncWorker& operator=(const AsyncWorker&) = delete;
  ~AsyncWorker() { stop(); }

  /// Starts the worker thread running `fn` on each job (set-up thread).
  void start(Fn fn) {
    if (thread_.joinable()) return;
    fn_ = std::move(fn);
    stop_.store(false, std::memory_order_relaxed);
    thread_ = std::thread([this] { run(); });
  }
  bool running() const noexcept { return thread_.joinable(); }
  /// Set-up thread, before start(): notified after each result is ready, so a stage released by
  /// input (its own wake signal) takes the result at once instead of at its next idle tick.
  void setResultWake(runtime::WakeSignal* wake) noexcept { result_wake_ = wake; }

  /// Tick thread. False if Capacity jobs are already waiting (nothing is handed over).
  bool submit(Job&& job) {
    if (!jobs_.tryPush(std::move(job))) return false;
    // release: the worker's acquire load of the counter sees the pushed job (the ring orders it
    // too; this pairs the wake-up).
    submitted_.fetch_add(1, std::memory_order_release);
    submitted_.notify_one();
    return true;
  }
  /// Tick thread: a finished result, if any.
  bool poll(Result& out) { return results_.tryPop(out); }
  /// Jobs handed over and not yet taken back as results (monitoring).
  std::size_t inFlightApprox() const noexcept {
    return jobs_.sizeApprox() + results_.sizeApprox() +
           (busy_.load(std::memory_order_relaxed) ? 1 : 0);
  }

  /// Stops and joins the worker (a job being worked on is finished first; waiting ones dropped).
  void stop() {
    if (!thread_.joinable()) return;
    stop_.store(true, std::memory_order_release);
    submitted_.fetch_add(1, std::memory_order_release);
    submitted_.notify_one();
    thread_.join();
  }

 private:
  void run() {
    for (;;) {
      const std::uint64_t seen = submitted_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_acquire)) return;
      Job job;
      bool worked = false;
      while (!stop_.load(std::memory_order_acquire) && jobs_.tryPop(job)) {
        worked = true;
        busy_.store(true, std::memory_order_relaxed);
        Result r = fn_(job);
        // The tick thread takes results every tick; wait for room if it fell behind.
        while (!results_.tryPush(std::move(r))) {
          if (stop_.load(std::memory_order_acquire)) {
            busy_.store(false, std::memory_order_relaxed);
            return;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        busy_.store(false, std::memory_order_relaxed);
        if (result_wake_ != nullptr) result_wake_->notify();
      }
      if (!worked) submitted_.wait(seen, std::memory_order_acquire);
    }
  }

  Fn fn_;
  runtime::WakeSignal* result_wake_ = nullptr;
  runtime::SpscRing<Job, Capacity> jobs_;
  runtime::SpscRing<Result, Capacity> results_;
  std::atomic<std::uint64_t> submitted_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> busy_{false};
  std::thread thread_;
};

}  // namespace divnav::graph::detail
