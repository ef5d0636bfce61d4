divnav_library(divnav_mapping
  SOURCES mapper.cpp rgbd_mapping_job.cpp
  PUBLIC_DEPS divnav_map divnav_io divnav_perception
  PRIVATE_DEPS divnav_models nlohmann_json::nlohmann_json spdlog::spdlog)
