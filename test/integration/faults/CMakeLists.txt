# The LVLM family of `divnav faults`: a fake LVLM server on 127.0.0.1 behind the decompose stage
# (label faults, ~15 s).
if(NOT TARGET divnav_faults)
  return()
endif()
divnav_test(test_faults_lvlm
  SOURCES lvlm_faults_test.cpp
  DEPS divnav_faults
  LABELS faults)

# Two namespaces joined by a veth pair (the partition scenarios and `demo --two-hosts`); root.
divnav_test(test_netns_link
  SOURCES netns_link_test.cpp
  DEPS divnav_faults
  LABELS integration)

# The other families, through the CLI as its users run it: each family its own test (its own
# baseline), short runs (250 ms period, 16 frames, 2 s stalls) and the time bounds x3 for a loaded
# machine; release build only (label nosan: the sanitizer suite skips them). Exit 77 (not root:
# no namespaces or cgroups) is a skip. Each scenario checks at its end that no process, named
# namespace or cgroup of it is left.
foreach(family kill stop loss partition sensor,wire overload,memory,disk)
  string(REPLACE "," "_" test_name "${family}")
  add_test(NAME faults_${test_name}
    COMMAND divnav faults run --scenario ${family} --period-ms 250 --frames 16 --fault-frame 6
            --stall-s 2 --bound-scale 3 --quiet)
  set_tests_properties(faults_${test_name} PROPERTIES
    LABELS "faults;nosan" SKIP_RETURN_CODE 77 TIMEOUT 600 RESOURCE_LOCK dds_heavy)
endforeach()

# Under the sanitizers (deploy/test.sh's ASan+UBSan suite): the families that exercise restarts,
# reloads and input checks, with the bounds x6 for the slower build; a sanitizer report from any
# stage process fails the scenario. (The timing families stay in the release suite.)
if(DIVNAV_SANITIZE)
  add_test(NAME faults_sanitized
    COMMAND divnav faults run --scenario kill-update,kill-query,sensor,wire,disk-readonly-at-start
            --period-ms 250 --frames 16 --fault-frame 6 --stall-s 2 --bound-scale 6 --quiet)
  set_tests_properties(faults_sanitized PROPERTIES
    LABELS "faults" SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK dds_heavy)
endif()
