# pipeline/: the algorithms as plain C++ libraries. No DDS, no ROS (house rule 1).
# Each module lives in src/<module>/ with its own CMakeLists.txt; headers in include/divnav/<module>/.
set(DIVNAV_PIPELINE_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)
foreach(module core map perception models io mcap mapping runtime language sim nav dataflow robot_io graph sim_stages mission eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()
