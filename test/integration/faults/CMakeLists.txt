# The LVLM family of `divnav faults`: a fake LVLM server on 127.0.0.1 behind the decompose stage
# (label faults, ~15 s).
if(NOT TARGET divnav_faults)
  return()
endif()
divnav_test(test_faults_lvlm
  SOURCES lvlm_faults_test.cpp
  DEPS divnav_faults
  LABELS faults)
