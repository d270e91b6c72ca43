# Camera models (templated, header-only) and the runtime-selectable Camera. Eigen only.
vloc_add_library(camera
  SOURCES camera.cc
  PUBLIC_DEPS vloc::geometry vloc::util Eigen3::Eigen)

vloc_add_test(NAME vloc_camera_test
  SOURCES camera_models_test.cc camera_test.cc
  DEPS vloc::camera)
