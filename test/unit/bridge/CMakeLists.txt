# Bridge codecs without a DDS domain (stages/bridge).
if(NOT TARGET divnav_bridge)
  return()
endif()
divnav_test(test_bridge_codecs
  SOURCES codecs_test.cpp
  DEPS divnav_bridge)
divnav_test(test_bridge_bit_packing
  SOURCES bit_packing_test.cpp
  DEPS divnav_bridge)
divnav_test(test_bridge_qos
  SOURCES qos_test.cpp
  DEPS divnav_bridge)
