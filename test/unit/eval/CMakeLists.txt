# The MultiON metrics on hand-made episode results.
divnav_test(test_eval
  SOURCES metrics_test.cpp
  DEPS divnav_eval)
