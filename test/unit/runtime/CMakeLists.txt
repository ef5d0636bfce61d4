# Runtime tests run in the normal, ASan/UBSan and clang-TSan suites (label tsan). One label only:
# divnav_test passes LABELS to gtest_discover_tests unescaped, so a list would lose all but the first.
divnav_test(test_runtime
  SOURCES spsc_ring_test.cpp triple_buffer_test.cpp fixed_rate_scheduler_test.cpp clock_test.cpp
          shutdown_test.cpp stage_health_test.cpp latency_histogram_test.cpp
          wake_signal_test.cpp health_table_test.cpp tick_trace_test.cpp host_clock_test.cpp
  DEPS divnav_runtime
  LABELS tsan)
