# divnav_eval: SIMULATION ONLY. MultiON-style episodes through the whole co-located graph in
# lockstep, ground-truth scoring and the metrics (docs/evaluation.md).
file(GLOB eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
divnav_library(divnav_eval
  SOURCES ${eval_sources}
  PUBLIC_DEPS divnav_graph divnav_sim_stages divnav_sim
  PRIVATE_DEPS nlohmann_json::nlohmann_json spdlog::spdlog)
