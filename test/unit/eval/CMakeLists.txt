# The MultiON metrics on hand-made episode results; the episode scoring on hand-made statuses.
divnav_test(test_eval
  SOURCES metrics_test.cpp episode_scorer_test.cpp
  DEPS divnav_eval)
