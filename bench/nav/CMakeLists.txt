add_executable(bm_nav bm_nav.cpp)
target_link_libraries(bm_nav PRIVATE divnav_options divnav_nav benchmark::benchmark)
