# The simulator stage and the YAML factories of the simulated stages (pipeline/src/sim_stages).
divnav_test(test_sim_stages
  SOURCES sim_stage_test.cpp
  DEPS divnav_sim_stages divnav_sim divnav_language divnav_test_support divnav_test_sim_scenes)
# The graph tests' fixtures for the I/O stages (a header).
target_include_directories(test_sim_stages PRIVATE ${PROJECT_SOURCE_DIR}/test/unit/graph)
