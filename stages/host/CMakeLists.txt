# divnav_host: runs stages in a process (stage registry + bus + bridges + stage threads + health).
if(NOT TARGET divnav_bridge OR NOT TARGET divnav_graph)
  return()
endif()
divnav_library(divnav_host
  SOURCES src/process_host.cpp src/launcher.cpp src/realtime.cpp src/systemd_units.cpp
          src/cyclone_config.cpp
  PUBLIC_DEPS divnav_bridge divnav_graph divnav_dds divnav_runtime yaml-cpp
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(divnav_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The version on the health topic: the project version and the commit at configure time.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=10 HEAD
  OUTPUT_VARIABLE divnav_git_commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT divnav_git_commit)
  set(divnav_git_commit "unknown")
endif()
set_source_files_properties(src/process_host.cpp PROPERTIES COMPILE_DEFINITIONS
  "DIVNAV_VERSION=\"${PROJECT_VERSION}+${divnav_git_commit}\"")
