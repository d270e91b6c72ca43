# Dataset readers (EuRoC, KITTI, TUM RGB-D, 4Seasons, vloc's own format) and trajectory IO.
vloc_add_library(dataset
  SOURCES
    internal/text_parsing.cc
    trajectory_io.cc
  PUBLIC_DEPS vloc::geometry)

vloc_add_test(NAME vloc_dataset_test
  SOURCES
    trajectory_io_test.cc
  DEPS vloc::dataset vloc::testing)
