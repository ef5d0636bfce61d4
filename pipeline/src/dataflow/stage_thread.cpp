#include "divnav/dataflow/stage_thread.hpp"

#include <pthread.h>

#include <chrono>
#include <string>
#include <thread>

namespace divnav::dataflow {

StageThread::StageThread(Stage& stage, runtime::Clock& clock) : stage_(stage), clock_(clock) {
  thread_ = std::thread([this] { run(); });
}

StageThread::~StageThread() { stopAndJoin(); }

void StageThread::stopAndJoin() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void StageThread::run() {
  // "dv-<stage>" in top -H, ps -L and gdb (the kernel keeps 15 characters).
  const std::string thread_name = ("dv-" + stage_.name()).substr(0, 15);
  (void)pthread_setname_np(pthread_self(), thread_name.c_str());
  runtime::FixedRateScheduler scheduler(clock_, stage_.schedule(), &stage_.health(),
                                        &stage_.wake());
  scheduler.run(
      [this](const runtime::Tick& t) {
        runtime::TickTrace* trace = stage_.tickTrace();
        const std::uint64_t seq_before = trace ? stage_.health().lastSourceSeq() : 0;
        const std::int64_t start_ns = trace ? runtime::monotonicNowNs() : 0;
        // TEST ONLY: a known extra time before the work (its outputs come that much later).
        if (const std::int64_t delay = stage_.testDelayNs(); delay > 0) {
          std::this_thread::sleep_for(std::chrono::nanoseconds(delay));
        }
        stage_.tick(TickContext{t.index, clock_.nowNs(), t.skipped_before, t.by_input});
        if (trace) {
          const std::uint64_t seq = stage_.health().lastSourceSeq();
          if (seq != seq_before) trace->record(seq, start_ns, runtime::monotonicNowNs());
        }
      },
      &stop_);
  stage_.stop();
}

}  // namespace divnav::dataflow
