divnav_library(divnav_core
  SOURCES status.cpp camera_intrinsics.cpp rigid_pose.cpp patch_grid.cpp
  PUBLIC_DEPS Eigen3::Eigen spdlog::spdlog)
target_include_directories(divnav_core PUBLIC ${DIVNAV_PIPELINE_INCLUDE})
