# divnav_nav: navigation algorithms without DDS (frontiers, clusters, goal selection, A*, path
# following, consensus filter, mission state machine). docs/navigation.md describes them.
file(GLOB nav_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
divnav_library(divnav_nav
  SOURCES ${nav_sources}
  PUBLIC_DEPS divnav_core divnav_map)
