# divnav_io: recorded RGB-D sequences in, map layer images out (file formats only, no algorithms
# of the map itself).
divnav_library(divnav_io
  SOURCES rgbd_sequence.cpp map_layer_image.cpp gravity_alignment.cpp pose_consistency.cpp
          timeline_chart.cpp
  PUBLIC_DEPS divnav_core
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json spdlog::spdlog)
target_include_directories(divnav_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
