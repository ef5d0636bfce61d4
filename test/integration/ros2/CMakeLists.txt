# The ROS 2 wire types (idl/ros2, docs/ros2.md) checked against Foxglove's independent ROS 2 CDR
# implementation (test/node/ros2_cdr_check.js with @foxglove/rosmsg2-serialization and the Jazzy
# definitions of @foxglove/rosmsg-msgs-common, installed by deploy/setup.sh), in both directions.
# The Foxglove test is skipped, saying why, without Node.js or the npm packages.
if(NOT TARGET divnav_dds OR NOT TARGET divnav_ros2_msgs)
  return()
endif()
find_program(DIVNAV_NODE_EXECUTABLE node PATHS /usr/bin)
if(NOT DIVNAV_NODE_EXECUTABLE)
  set(DIVNAV_NODE_EXECUTABLE /usr/bin/node)
endif()
divnav_test(test_ros2_wire
  SOURCES ros2_wire_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../dds/dds_test_support.cpp
  DEPS divnav_dds divnav_ros2_msgs nlohmann_json::nlohmann_json
  LABELS integration)
if(TARGET test_ros2_wire)
  target_include_directories(test_ros2_wire PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dds)
  target_compile_definitions(test_ros2_wire PRIVATE
    DIVNAV_NODE_EXECUTABLE="${DIVNAV_NODE_EXECUTABLE}"
    DIVNAV_ROS2_CDR_CHECK_JS="${PROJECT_SOURCE_DIR}/test/node/ros2_cdr_check.js"
    DIVNAV_NODE_MODULES="${PROJECT_SOURCE_DIR}/test/node/node_modules")
endif()

# The ros2_ingest stage (stages/ros2) on ROS 2 samples published over DDS in the test's own
# loopback domain, and in a process host (the participant handed to it; refused without DDS).
if(TARGET divnav_ros2 AND TARGET divnav_host)
  divnav_test(test_ros2_ingest
    SOURCES ros2_ingest_test.cpp topic_survey_test.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/../dds/dds_test_support.cpp
    DEPS divnav_ros2 divnav_host divnav_dds
    LABELS integration)
  target_include_directories(test_ros2_ingest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dds)
endif()

# The ros2_out and ros2_instructions stages (stages/ros2): local messages on a bus out as ROS 2
# samples (grids, path, markers, status JSON, cmd_vel) read back over DDS in the test's own
# loopback domain, and std_msgs/String in as instructions; malformed input refused and counted.
if(TARGET divnav_ros2 AND TARGET divnav_host)
  divnav_test(test_ros2_output
    SOURCES ros2_output_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../dds/dds_test_support.cpp
    DEPS divnav_ros2 divnav_host divnav_dds nlohmann_json::nlohmann_json
    LABELS integration)
  target_include_directories(test_ros2_output PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dds)
endif()

# End to end (issue 16): `divnav sim-ros2` -> `divnav replay --restamp` -> the mapping part of
# deploy/layouts/ros2-robot.yaml under `divnav launch` -> nav_msgs/OccupancyGrid, compared with
# the map built in the test from the same recording. Real binaries (~40 s).
if(TARGET divnav_ros2 AND TARGET divnav_host AND TARGET divnav)
  divnav_test(test_ros2_robot_layout
    SOURCES ros2_robot_layout_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../dds/dds_test_support.cpp
    DEPS divnav_ros2 divnav_dds divnav_mapping divnav_graph divnav_sim divnav_mcap yaml-cpp
    LABELS integration)
  target_include_directories(test_ros2_robot_layout PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dds
                             ${PROJECT_SOURCE_DIR}/test/support)
  target_compile_definitions(test_ros2_robot_layout PRIVATE DIVNAV_CLI="$<TARGET_FILE:divnav>")
  add_dependencies(test_ros2_robot_layout divnav)
endif()
