# The core stages over Cyclone DDS as `divnav process` children on loopback (label integration):
# S_comb equals the library result bitwise in one-process and multi-process layouts; restart of the
# update process; a late query process; malformed samples.
if(NOT TARGET divnav_host OR NOT TARGET divnav)
  return()
endif()
divnav_test(test_dataflow_dds
  SOURCES dataflow_dds_test.cpp
  DEPS divnav_host divnav_bridge divnav_test_support
  LABELS integration)
target_compile_definitions(test_dataflow_dds PRIVATE DIVNAV_CLI="$<TARGET_FILE:divnav>")
add_dependencies(test_dataflow_dds divnav)
