add_executable(bm_map bm_map.cpp)
target_link_libraries(bm_map PRIVATE divnav_options divnav_map divnav_mapping divnav_test_support benchmark::benchmark)
