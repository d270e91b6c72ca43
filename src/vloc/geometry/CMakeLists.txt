vloc_add_library(geometry
  SOURCES rigid3d.cc sim3d.cc trajectory.cc triangulation.cc umeyama.cc
  PUBLIC_DEPS vloc::util Eigen3::Eigen)

vloc_add_test(NAME vloc_geometry_test
  SOURCES rigid3d_test.cc sim3d_test.cc triangulation_test.cc umeyama_test.cc
  DEPS vloc::geometry)
