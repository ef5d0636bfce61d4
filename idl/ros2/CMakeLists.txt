# ROS 2 wire types (docs/ros2.md): the ROS 2 Jazzy message definitions as the DDS types rmw_cyclonedds
# puts on the wire, compiled by idlc exactly like DivNav.idl (idl/CMakeLists.txt): idlc_generate()
# makes an INTERFACE library whose sources are the generated .c, wrapped ONCE in the static library
# divnav_ros2_msgs; everything else links divnav_ros2_msgs only.
set(divnav_ros2_idl_files
  ${CMAKE_CURRENT_SOURCE_DIR}/builtin_interfaces.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/std_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/sensor_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/nav_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/tf2_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/visualization_msgs.idl)
# The files #include each other ("std_msgs.idl"); idlc finds them through INCLUDES.
idlc_generate(TARGET divnav_ros2_idl FILES ${divnav_ros2_idl_files}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
  WARNINGS no-implicit-extensibility)
add_library(divnav_ros2_msgs STATIC ${CMAKE_CURRENT_SOURCE_DIR}/ros2_msgs.c)
target_link_libraries(divnav_ros2_msgs PRIVATE divnav_ros2_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(divnav_ros2_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
# Generated C: not held to the project's warning flags (it is idlc's code, not ours).
set_target_properties(divnav_ros2_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
