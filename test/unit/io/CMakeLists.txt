divnav_test(test_io
  SOURCES rgbd_sequence_test.cpp map_layer_image_test.cpp gravity_alignment_test.cpp
          pose_consistency_test.cpp timeline_chart_test.cpp
  DEPS divnav_io ${OpenCV_LIBS})
target_include_directories(test_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
