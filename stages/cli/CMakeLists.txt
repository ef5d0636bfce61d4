# The `divnav` command line: each cmd_*.cpp is one subcommand; the other files are their shared parts.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# `divnav faults` parts that tests link directly (the LVLM scenarios, the network-namespace link
# and the tool runner) go into a static library.
set(faults_lib_sources ${CMAKE_CURRENT_SOURCE_DIR}/faults_lvlm.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/netns_link.cpp ${CMAKE_CURRENT_SOURCE_DIR}/run_tool.cpp)
list(REMOVE_ITEM cli_sources ${faults_lib_sources})
# Debian's cpp-httplib is a compiled library whose ABI depends on the defines in its .pc file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(divnav_faults STATIC ${faults_lib_sources})
target_include_directories(divnav_faults PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(divnav_faults
  PUBLIC divnav_core divnav_dataflow divnav_graph divnav_sim_stages divnav_language nlohmann_json::nlohmann_json
  PRIVATE divnav_options spdlog::spdlog PkgConfig::CPP_HTTPLIB)
add_executable(divnav ${cli_sources})
target_link_libraries(divnav PRIVATE divnav_options divnav_faults CLI11::CLI11 spdlog::spdlog)
target_include_directories(divnav PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Link every library that exists in this build (modules are added as they are written).
foreach(lib divnav_core divnav_map divnav_perception divnav_mapping divnav_io divnav_language divnav_sim divnav_runtime
            divnav_nav divnav_mission divnav_dds divnav_stages divnav_dataflow divnav_graph divnav_sim_stages
            divnav_eval divnav_bridge divnav_record divnav_ros2 divnav_host)
  if(TARGET ${lib})
    target_link_libraries(divnav PRIVATE ${lib})
  endif()
endforeach()
# `divnav demo` (multi-process) falls back to the source tree's loopback Cyclone config.
target_compile_definitions(divnav PRIVATE
  DIVNAV_DEFAULT_DDS_CONFIG="${PROJECT_SOURCE_DIR}/deploy/cyclone/loopback.xml")
