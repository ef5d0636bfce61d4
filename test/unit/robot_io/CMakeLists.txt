divnav_test(test_robot_io
  SOURCES frame_sync_test.cpp path_follower_test.cpp
  DEPS divnav_robot_io)
