# SIMULATION ONLY. The whole co-located graph on small fixed scenes (docs/evaluation.md), and the
# rule decomposer on generated episodes' instructions.
divnav_test(test_eval_e2e
  SOURCES remote_on_the_sofa_test.cpp stated_constraints_test.cpp generated_instructions_test.cpp
  DEPS divnav_eval divnav_test_sim_scenes
  LABELS integration)
