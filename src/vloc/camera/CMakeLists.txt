# Camera models (templated, header-only) and the runtime-selectable Camera. Eigen only.
vloc_add_library(camera
  SOURCES camera.cc
  PUBLIC_DEPS vloc::geometry vloc::util Eigen3::Eigen)
