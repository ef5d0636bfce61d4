# The simulator stage and the YAML factories of the simulated stages (pipeline/src/sim_stages).
divnav_test(test_sim_stages
  SOURCES sim_stage_test.cpp
  DEPS divnav_sim_stages divnav_sim divnav_language divnav_test_support divnav_test_sim_scenes)
# The graph tests' fixtures for the I/O stages (a header).
target_include_directories(test_sim_stages PRIVATE ${PROJECT_SOURCE_DIR}/test/unit/graph)
# encode / detect / decompose with model cards (tiny TorchScript modules the test saves; without
# the TorchScript component: the refusal).
divnav_test(test_model_stages
  SOURCES model_stages_test.cpp
  DEPS divnav_sim_stages divnav_models)
if(DIVNAV_HAVE_TORCH AND TARGET test_model_stages)
  target_include_directories(test_model_stages SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(test_model_stages PRIVATE ${TORCH_LIBRARIES})
  target_compile_definitions(test_model_stages PRIVATE DIVNAV_TEST_HAVE_TORCH=1)
endif()
