# Reference implementations and fixtures shared by tests (house style: CPU references in a test lib).
add_library(divnav_test_support STATIC reference_integrator.cpp synthetic_frames.cpp graph_sequence.cpp)
target_link_libraries(divnav_test_support PUBLIC divnav_options divnav_map divnav_mapping GTest::gtest)
target_include_directories(divnav_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The malloc interposer, linked only into nosan binaries (object library: the symbols must reach
# the executable even though nothing references them by name).
add_library(divnav_test_malloc_counter OBJECT malloc_counter.cpp)
target_link_libraries(divnav_test_malloc_counter PUBLIC divnav_options)
target_include_directories(divnav_test_malloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# SIMULATION ONLY: hand-made scenes shared by the simulator, stage and evaluation tests.
if(TARGET divnav_sim)
  add_library(divnav_test_sim_scenes STATIC sim_test_scenes.cpp)
  target_link_libraries(divnav_test_sim_scenes PUBLIC divnav_options divnav_sim)
  target_include_directories(divnav_test_sim_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
endif()
