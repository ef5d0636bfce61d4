# `divnav demo` in its default mode: every stage a `divnav process` over Cyclone DDS on loopback,
# the demo process a monitor (label integration; runs the real binary, ~1-2 min).
if(NOT TARGET divnav_host OR NOT TARGET divnav)
  return()
endif()
divnav_test(test_demo_dds
  SOURCES demo_dds_test.cpp
  DEPS nlohmann_json::nlohmann_json divnav_test_sim_scenes divnav_sim
  LABELS integration)
target_compile_definitions(test_demo_dds PRIVATE DIVNAV_CLI="$<TARGET_FILE:divnav>")
add_dependencies(test_demo_dds divnav)
