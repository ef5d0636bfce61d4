# divnav_bridge: dataflow topics <-> Cyclone DDS (codecs per message type, a bridge per topic).
if(NOT TARGET divnav_dds OR NOT TARGET divnav_dataflow)
  return()
endif()
divnav_library(divnav_bridge
  SOURCES src/codecs_common.cpp src/codecs_perception.cpp src/codecs_map.cpp src/codecs_language.cpp
          src/codecs_mission.cpp src/bridge.cpp
  PUBLIC_DEPS divnav_dds divnav_dataflow divnav_map divnav_nav divnav_language
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(divnav_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
