# divnav_sim_stages: SIMULATION ONLY. The simulator stage, the simulated encoder / detector /
# text encoder / validator behind the stages' interfaces, and the YAML factories of the
# scene-backed stages. divnav_graph does not depend on it (a robot build links graph alone).
file(GLOB sim_stages_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
divnav_library(divnav_sim_stages
  SOURCES ${sim_stages_sources}
  PUBLIC_DEPS divnav_graph divnav_sim
  PRIVATE_DEPS spdlog::spdlog divnav_models)
