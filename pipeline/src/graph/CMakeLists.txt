# divnav_graph: the stages of the dataflow graph as plain C++ (no DDS, no simulator): integrate,
# update, query, blend, select, mission, encode, detect, decompose, validate over their
# interfaces. stages/ runs them in processes and bridges their topics to DDS; the simulated
# variants are in divnav_sim_stages. yaml-cpp is public: the stage registry's factories take
# YAML nodes.
file(GLOB graph_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
divnav_library(divnav_graph
  SOURCES ${graph_sources}
  PUBLIC_DEPS divnav_dataflow divnav_map divnav_nav divnav_perception divnav_language yaml-cpp
  PRIVATE_DEPS spdlog::spdlog divnav_models)
# The sim seam: no source or header of the graph includes the simulator (checked at configure).
file(GLOB graph_headers ${DIVNAV_PIPELINE_INCLUDE}/divnav/graph/*.hpp)
foreach(f ${graph_sources} ${graph_headers})
  file(STRINGS ${f} sim_includes REGEX "#include \"divnav/(sim|sim_stages)/")
  if(sim_includes)
    message(FATAL_ERROR "${f} includes the simulator (${sim_includes}); simulated parts belong "
                        "in pipeline/src/sim_stages")
  endif()
endforeach()
