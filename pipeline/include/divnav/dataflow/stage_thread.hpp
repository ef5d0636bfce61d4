#pragma once
/// @file stage_thread.hpp
/// Runs one stage on its own worker thread at its fixed rate (real time or any injected clock).

#include <atomic>
#include <thread>

#include "divnav/dataflow/stage.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::dataflow {

class StageThread {
 public:
  /// Starts the worker. The stage and the clock must outlive the thread. The owner stops it (the
  /// process host does so when SIGINT/SIGTERM sets the shutdown flag).
  StageThread(Stage& stage, runtime::Clock& clock);
  ~StageThread();  ///< Joins.
  StageThread(const StageThread&) = delete;
  StageThread& operator=(const StageThread&) = delete;

  /// Stops after the current tick (or wakes a sleeping worker), runs stage.stop(), joins.
  void stopAndJoin();

 private:
  void run();

  Stage& stage_;
  runtime::Clock& clock_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace divnav::dataflow
