# divnav_record: DDS topics to and from MCAP files, as raw CDR samples (no decoding): the
# recorder and the replayer behind `divnav record`, `divnav replay` and `divnav demo --record`.
if(NOT TARGET divnav_bridge OR NOT TARGET divnav_mcap)
  return()
endif()
# The IDL is every recorded channel's schema (omgidl): compiled into the library as text.
file(READ ${PROJECT_SOURCE_DIR}/idl/DivNav.idl DIVNAV_IDL_TEXT)
configure_file(src/idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/DivNav.idl)
divnav_library(divnav_record
  SOURCES src/recorder.cpp src/replayer.cpp ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp
  PUBLIC_DEPS divnav_bridge divnav_dds divnav_mcap
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(divnav_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
