vloc_add_library(camera
  SOURCES placeholder.cc
  PUBLIC_DEPS vloc::geometry)
