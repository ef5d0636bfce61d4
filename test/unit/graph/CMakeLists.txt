# Stage cores of pipeline/src/graph, run in lockstep on in-process topics (no DDS). Every
# *_test.cpp here is part of test_graph.
file(GLOB graph_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(graph_tests)
  divnav_test(test_graph
    SOURCES ${graph_tests}
    DEPS divnav_graph divnav_sim divnav_language divnav_test_support)
endif()
