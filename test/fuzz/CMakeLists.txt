# Fuzz targets for every decoder of external input (docs/faults.md, "Fuzzing"). One
# <name>_fuzz.cpp per target defines LLVMFuzzerTestOneInput; corpus/<name>/ is its seed corpus.
# - Default builds (release, gcc ASan/UBSan): each target is linked to replay_main.cpp, which runs
#   the corpus plus DIVNAV_FUZZ_MUTATIONS deterministic mutations of every file; ctest label fuzz.
# - DIVNAV_FUZZ=ON (clang): linked with libFuzzer (-fsanitize=fuzzer, ASan + UBSan everywhere);
#   the ctest entries then replay the corpus once (-runs=0); deploy/fuzz.sh does the long runs.
set(DIVNAV_FUZZ_MUTATIONS 300 CACHE STRING "Mutations per corpus file in the replay tests (label fuzz)")
add_custom_target(fuzz_targets)

function(divnav_fuzz_target name)
  cmake_parse_arguments(ARG "" "MUTATIONS" "DEPS" ${ARGN})
  if(NOT ARG_MUTATIONS)
    set(ARG_MUTATIONS ${DIVNAV_FUZZ_MUTATIONS})
  endif()
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(exe ${name}_fuzz)
  if(DIVNAV_FUZZ)
    add_executable(${exe} ${name}_fuzz.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${name} COMMAND ${exe} -runs=0 ${corpus})
  else()
    add_executable(${exe} ${name}_fuzz.cpp replay_main.cpp)
    add_test(NAME fuzz.${name}
             COMMAND ${exe} --mutations ${ARG_MUTATIONS} --keep-input
                     ${CMAKE_CURRENT_BINARY_DIR}/${name}.last-input ${corpus})
  endif()
  target_link_libraries(${exe} PRIVATE divnav_options ${ARG_DEPS})
  target_compile_definitions(${exe} PRIVATE DIVNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
  add_dependencies(fuzz_targets ${exe})
endfunction()

divnav_fuzz_target(scene_json DEPS divnav_sim)
divnav_fuzz_target(episode_json DEPS divnav_sim)
divnav_fuzz_target(decomposition_json DEPS divnav_language)
divnav_fuzz_target(instruction DEPS divnav_language)
divnav_fuzz_target(lvlm_reply DEPS divnav_language)
divnav_fuzz_target(lexicon_yaml DEPS divnav_language)
divnav_fuzz_target(rgbd_files DEPS divnav_io)
if(TARGET divnav_bridge)
  # 38 seeds, the slowest target per input: fewer mutations each.
  divnav_fuzz_target(dds_sample DEPS divnav_bridge MUTATIONS 100)
  # The seed writer of corpus/dds_sample (not a test; rerun when a topic type changes).
  add_executable(dds_sample_seeds EXCLUDE_FROM_ALL dds_sample_seeds.cpp)
  target_link_libraries(dds_sample_seeds PRIVATE divnav_options divnav_bridge)
endif()
if(TARGET divnav_host AND TARGET divnav_sim_stages)
  divnav_fuzz_target(layout_yaml DEPS divnav_host)
  divnav_fuzz_target(stage_yaml DEPS divnav_host divnav_sim_stages)
endif()
