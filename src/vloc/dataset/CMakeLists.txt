vloc_add_library(dataset
  SOURCES placeholder.cc
  PUBLIC_DEPS vloc::geometry)
