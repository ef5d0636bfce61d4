# DDS integration tests: in-process and two-process (the test binary re-runs itself as the peer)
# on loopback, each run isolated by its own domain id and Discovery/Tag (deploy/cyclone/loopback.xml).
if(NOT TARGET divnav_dds)
  return()
endif()
idlc_generate(TARGET divnav_bound_test_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/BoundTest.idl
  NO_TYPE_INFO WARNINGS no-implicit-extensibility)
add_library(divnav_bound_test_msgs STATIC ${CMAKE_CURRENT_SOURCE_DIR}/bound_test_msgs.c)
target_link_libraries(divnav_bound_test_msgs PRIVATE divnav_bound_test_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(divnav_bound_test_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

# No DDS domain needed: status mapping, sequence views, QoS objects, handle moves.
divnav_test(test_dds_common
  SOURCES dds_status_test.cpp sequence_test.cpp log_sink_test.cpp
  DEPS divnav_dds)

divnav_test(test_dds_integration
  SOURCES dds_test_support.cpp round_trip_test.cpp durability_test.cpp bounds_test.cpp
          status_test.cpp two_process_test.cpp bridge_send_fault_test.cpp
  DEPS divnav_dds divnav_runtime divnav_bound_test_msgs divnav_bridge
  LABELS integration)

# StageHealth publishing (a scheduler thread and Cyclone's), also run in the clang-TSan suite.
divnav_test(test_dds_health
  SOURCES dds_test_support.cpp health_publisher_test.cpp tsan_suppressions.cpp
  DEPS divnav_dds divnav_runtime
  LABELS tsan)
