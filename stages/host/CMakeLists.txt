# divnav_host: runs stages in a process (stage registry + bus + bridges + stage threads + health).
if(NOT TARGET divnav_bridge OR NOT TARGET divnav_graph)
  return()
endif()
divnav_library(divnav_host
  SOURCES src/process_host.cpp src/launcher.cpp src/realtime.cpp
  PUBLIC_DEPS divnav_bridge divnav_graph divnav_dds divnav_runtime yaml-cpp
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(divnav_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
