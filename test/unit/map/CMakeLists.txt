divnav_test(test_map
  SOURCES grid_geometry_test.cpp half_float_test.cpp belief_map_test.cpp exploration_layers_test.cpp
          pixel_weights_test.cpp sparse_patch_operator_test.cpp feature_integrator_test.cpp
          similarity_engine_test.cpp blend_test.cpp
  DEPS divnav_map divnav_test_support)
target_sources(test_map PRIVATE map_checkpoint_test.cpp)
target_sources(test_map PRIVATE sliding_window_extremum_test.cpp)
divnav_test(test_map_allocation SOURCES allocation_test.cpp
            DEPS divnav_map divnav_test_support divnav_test_malloc_counter
            LABELS nosan)
target_sources(test_map PRIVATE multi_dot_test.cpp)
target_sources(test_map PRIVATE projection_test.cpp)
