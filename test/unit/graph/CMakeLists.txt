# Stage cores of pipeline/src/graph, run in lockstep on in-process topics (no DDS). Every
# *_test.cpp here is part of test_graph; *_fixture*.cpp files are shared helpers.
file(GLOB graph_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB graph_fixtures CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fixture*.cpp)
if(graph_tests)
  divnav_test(test_graph
    SOURCES ${graph_tests} ${graph_fixtures}
    DEPS divnav_graph divnav_sim_stages divnav_sim divnav_language divnav_test_support divnav_test_sim_scenes)
endif()
divnav_test(test_graph_allocation
  SOURCES steady_state_allocation.cpp core_graph_fixture.cpp
  DEPS divnav_graph divnav_sim_stages divnav_sim divnav_language divnav_test_support divnav_test_malloc_counter
       divnav_test_sim_scenes
  LABELS nosan)
