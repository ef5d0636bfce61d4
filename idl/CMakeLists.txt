# Topic types: DivNav.idl compiled by Cyclone's idlc (C backend).
# idlc_generate() makes an INTERFACE library whose sources are the generated .c; every target linking
# it would recompile them (duplicate type descriptors if two reach one binary). So it is wrapped ONCE
# in the static library divnav_msgs, and everything else links divnav_msgs only (dds-notes.md sec. 2).
idlc_generate(TARGET divnav_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/DivNav.idl
  WARNINGS no-implicit-extensibility)
add_library(divnav_msgs STATIC ${CMAKE_CURRENT_SOURCE_DIR}/divnav_msgs.c)
target_link_libraries(divnav_msgs PRIVATE divnav_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(divnav_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
# Generated C: not held to the project's warning flags (it is idlc's code, not ours).
set_target_properties(divnav_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_subdirectory(ros2)
