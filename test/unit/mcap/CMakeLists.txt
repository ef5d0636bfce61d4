divnav_test(test_mcap
  SOURCES mcap_test.cpp
  DEPS divnav_mcap)
