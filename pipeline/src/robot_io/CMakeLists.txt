# divnav_robot_io: a robot's camera, camera-info and pose streams into observations (no DDS: the
# ROS 2 ingest in stages/ros2 hands its samples over as views).
divnav_library(divnav_robot_io
  SOURCES frame_sync.cpp
  PUBLIC_DEPS divnav_core divnav_dataflow Eigen3::Eigen)
