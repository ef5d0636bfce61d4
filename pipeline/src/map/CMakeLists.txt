# divnav_map: belief map, feature integration, similarity and blending (pipeline/include/divnav/
# {map,integrators,query}); sources in src/map, src/integrators and src/query.
file(GLOB map_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../integrators/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../query/*.cpp)
divnav_library(divnav_map
  SOURCES ${map_sources}
  PUBLIC_DEPS divnav_core Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE_DEPS SuiteSparse::cholmod)
target_include_directories(divnav_map PUBLIC ${OpenCV_INCLUDE_DIRS})
