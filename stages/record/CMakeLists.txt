# divnav_record: DDS topics to and from MCAP files, as raw CDR samples (no decoding): the
# recorder and the replayer behind `divnav record`, `divnav replay` and `divnav demo --record`.
if(NOT TARGET divnav_bridge OR NOT TARGET divnav_mcap OR NOT TARGET divnav_ros2)
  return()
endif()
# The IDL is every recorded channel's schema (omgidl): compiled into the library as text.
file(READ ${PROJECT_SOURCE_DIR}/idl/DivNav.idl DIVNAV_IDL_TEXT)
configure_file(src/idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp @ONLY)
# The ROS 2 types' ros2msg schemas (idl/ros2/ros2msg_definitions.json), compiled in likewise.
file(READ ${PROJECT_SOURCE_DIR}/idl/ros2/ros2msg_definitions.json DIVNAV_ROS2MSG_JSON)
configure_file(src/ros2msg_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/ros2msg_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/DivNav.idl
             ${PROJECT_SOURCE_DIR}/idl/ros2/ros2msg_definitions.json)
divnav_library(divnav_record
  SOURCES src/recorder.cpp src/replayer.cpp src/ros2_catalog.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp ${CMAKE_CURRENT_BINARY_DIR}/ros2msg_text.cpp
  PUBLIC_DEPS divnav_bridge divnav_dds divnav_mcap divnav_ros2_msgs divnav_ros2
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json)
target_include_directories(divnav_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
