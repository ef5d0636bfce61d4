# SIMULATION ONLY: tests of the built-in simulator (divnav_sim).
divnav_test(test_sim
  SOURCES scene_test.cpp agent_test.cpp renderer_test.cpp encoder_test.cpp
    detector_test.cpp validator_test.cpp episode_test.cpp scene_relations_test.cpp
  DEPS divnav_sim divnav_test_sim_scenes)

# S_comb on the real belief map (issue 4 acceptance): only when the map library is in the build.
if(TARGET divnav_map)
  divnav_test(test_sim_map SOURCES sim_map_scomb_test.cpp
    DEPS divnav_sim divnav_map divnav_test_sim_scenes)
endif()
