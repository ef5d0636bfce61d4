divnav_test(test_core SOURCES rigid_pose_test.cpp patch_grid_test.cpp camera_intrinsics_test.cpp DEPS divnav_core)
