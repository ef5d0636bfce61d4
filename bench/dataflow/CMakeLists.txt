# End-to-end latency observation -> S_comb (in-process, all-in-one over DDS, one process per stage)
# and per-hop latency per topic next to ddsperf (docs/benchmarks.md, "Dataflow").
if(NOT TARGET divnav_host OR NOT TARGET divnav)
  return()
endif()
add_executable(bench_dataflow_latency dataflow_latency_bench.cpp)
target_link_libraries(bench_dataflow_latency PRIVATE divnav_options divnav_host CLI11::CLI11)
target_compile_definitions(bench_dataflow_latency PRIVATE DIVNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DIVNAV_CLI="$<TARGET_FILE:divnav>")
add_dependencies(bench_dataflow_latency divnav)
