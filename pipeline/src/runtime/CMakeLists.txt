# divnav_runtime: stage runtime without DDS (scheduler, clocks, lock-free channels, health, shutdown).
divnav_library(divnav_runtime
  SOURCES clock.cpp host_clock.cpp fixed_rate_scheduler.cpp health_table.cpp latency_histogram.cpp shutdown.cpp
          tick_trace.cpp wake_signal.cpp
  PUBLIC_DEPS divnav_core)
