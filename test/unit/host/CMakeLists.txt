# The process host's pieces that need no DDS domain (stages/host).
if(NOT TARGET divnav_host)
  return()
endif()
divnav_test(test_host
  SOURCES realtime_test.cpp process_host_config_test.cpp launcher_test.cpp
          systemd_units_test.cpp cyclone_config_test.cpp
  DEPS divnav_host)
