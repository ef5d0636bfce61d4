divnav_test(test_nav
  SOURCES frontier_extractor_test.cpp cluster_extractor_test.cpp goal_selector_test.cpp
          a_star_planner_test.cpp path_follower_test.cpp consensus_filter_test.cpp
          mission_state_machine_test.cpp mission_controller_test.cpp map_to_goal_test.cpp
          exploration_loop_test.cpp
  DEPS divnav_nav)
# Replaces global operator new to count allocations; sanitizers replace it too (label nosan).
divnav_test(test_nav_alloc
  SOURCES nav_allocation_test.cpp
  DEPS divnav_nav
  LABELS nosan)
