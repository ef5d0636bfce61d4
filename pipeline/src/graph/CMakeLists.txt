# divnav_graph: the stages of the dataflow graph as plain C++ (no DDS): integrate, update, query,
# blend, select. stages/ runs them in processes and bridges their topics to DDS.
file(GLOB graph_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
divnav_library(divnav_graph
  SOURCES ${graph_sources}
  PUBLIC_DEPS divnav_dataflow divnav_map divnav_nav divnav_sim divnav_language yaml-cpp
  PRIVATE_DEPS spdlog::spdlog)
