# SIMULATION ONLY. The whole co-located graph on a small fixed scene (docs/evaluation.md).
divnav_test(test_eval_e2e
  SOURCES remote_on_the_sofa_test.cpp
  DEPS divnav_eval divnav_test_sim_scenes
  LABELS integration)
