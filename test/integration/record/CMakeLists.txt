# divnav record / replay (stages/record): pipeline topics into MCAP and back over DDS, in one
# test process on its own loopback domain.
if(NOT TARGET divnav_record)
  return()
endif()
divnav_test(test_record_replay
  SOURCES record_replay_test.cpp ../dds/dds_test_support.cpp
  DEPS divnav_record divnav_ros2 divnav_dds divnav_runtime nlohmann_json::nlohmann_json
  LABELS integration)
target_include_directories(test_record_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../dds)
