# stages/: DDS adapters and the `divnav` command line. Each subfolder with a CMakeLists.txt is built.
foreach(dir dds bridge ros2 record host cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
