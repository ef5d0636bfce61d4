# Per-hop DDS latency at several payload sizes: in-process vs two processes on loopback, with
# ddsperf's figures for the same sizes from the same run (see docs/deploy.md and the program's --help).
if(NOT TARGET divnav_dds)
  return()
endif()
add_executable(bench_dds_latency dds_latency_bench.cpp)
target_link_libraries(bench_dds_latency PRIVATE divnav_options divnav_dds CLI11::CLI11)
target_compile_definitions(bench_dds_latency PRIVATE DIVNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
