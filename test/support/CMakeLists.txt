# Reference implementations and fixtures shared by tests (house style: CPU references in a test lib).
add_library(divnav_test_support STATIC reference_integrator.cpp synthetic_frames.cpp)
target_link_libraries(divnav_test_support PUBLIC divnav_options divnav_map)
target_include_directories(divnav_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
