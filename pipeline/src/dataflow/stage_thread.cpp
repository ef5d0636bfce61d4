#include "divnav/dataflow/stage_thread.hpp"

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
  runtime::FixedRateScheduler scheduler(clock_, stage_.schedule(), &stage_.health(),
                                        &stage_.wake());
  scheduler.run(
      [this](const runtime::Tick& t) {
        stage_.tick(TickContext{t.index, clock_.nowNs(), t.skipped_before, t.by_input});
      },
      &stop_);
  stage_.stop();
}

}  // namespace divnav::dataflow
