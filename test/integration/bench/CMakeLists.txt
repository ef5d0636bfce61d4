# `divnav bench latency` as its users run it (the real binary; label integration, ~30 s).
if(NOT TARGET divnav_host OR NOT TARGET divnav)
  return()
endif()
divnav_test(test_bench_latency
  SOURCES bench_latency_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(test_bench_latency PRIVATE DIVNAV_CLI="$<TARGET_FILE:divnav>")
# (DIVNAV_SOURCE_DIR comes from the project options.)
add_dependencies(test_bench_latency divnav)
