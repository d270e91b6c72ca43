vloc_add_library(eval
  SOURCES placeholder.cc
  PUBLIC_DEPS vloc::geometry)
