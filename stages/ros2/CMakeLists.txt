# divnav_ros2: a ROS 2 robot's topics straight over DDS (the ROS 2 wire types of idl/ros2): the
# ros2_ingest stage (camera + pose in, observations out), ros2_out (maps, path, cmd_vel, markers,
# status out) and ros2_instructions (std_msgs/String in, instructions out).
if(NOT TARGET divnav_dds OR NOT TARGET divnav_ros2_msgs)
  return()
endif()
divnav_library(divnav_ros2
  SOURCES src/ingest_stage.cpp src/camera_extrinsic.cpp src/topic_survey.cpp src/output_stage.cpp src/instruction_stage.cpp
  PUBLIC_DEPS divnav_dds divnav_ros2_msgs divnav_robot_io divnav_graph divnav_dataflow
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json)
target_include_directories(divnav_ros2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
