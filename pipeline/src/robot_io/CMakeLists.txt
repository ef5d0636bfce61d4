# divnav_robot_io: a robot's camera, camera-info and pose streams into observations, and a path
# follower for its base (no DDS: the ROS 2 stages in stages/ros2 hand their samples over).
divnav_library(divnav_robot_io
  SOURCES frame_sync.cpp path_follower.cpp
  PUBLIC_DEPS divnav_core divnav_dataflow Eigen3::Eigen)
