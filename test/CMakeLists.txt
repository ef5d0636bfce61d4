# Tests mirror the source tree: test/unit/<module>/ for pipeline/src/<module>/.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/CMakeLists.txt)
  add_subdirectory(support)
endif()
foreach(module core map query perception models io mcap mapping runtime language sim nav dataflow robot_io graph sim_stages mission eval bridge
               host)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/CMakeLists.txt)
    add_subdirectory(unit/${module})
  endif()
endforeach()
file(GLOB integration_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/integration/*)
foreach(dir ${integration_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# Fuzz targets (label fuzz; DIVNAV_FUZZ=ON: libFuzzer builds for deploy/fuzz.sh).
add_subdirectory(fuzz)
