divnav_library(divnav_perception
  SOURCES colour_patch_encoder.cpp
  PUBLIC_DEPS divnav_core)
