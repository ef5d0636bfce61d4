# divnav_dds: the thin RAII layer over Cyclone's C API (stages/dds). Stages link this and
# divnav_msgs (the generated topic types) and nothing else DDS-related.
if(NOT TARGET divnav_msgs)
  return()
endif()
divnav_library(divnav_dds
  SOURCES src/dds_status.cpp src/entity.cpp src/participant.cpp src/qos.cpp src/waitset.cpp
          src/health_monitor.cpp src/health_publisher.cpp src/log_sink.cpp src/serialized.cpp
  PUBLIC_DEPS divnav_core divnav_runtime divnav_msgs CycloneDDS::ddsc Eigen3::Eigen)
target_include_directories(divnav_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
