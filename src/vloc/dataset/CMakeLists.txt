# Dataset readers (EuRoC, KITTI, TUM RGB-D, 4Seasons, vloc's own format), the Sequence they
# return, and trajectory IO. OpenCV decodes and rectifies images; it stops at this module.
vloc_add_library(dataset
  SOURCES
    internal/text_parsing.cc
    internal/image_header.cc
    image_file.cc
    trajectory_io.cc
    stereo_rectifier.cc
    depth.cc
    sequence.cc
    euroc_reader.cc
    tum_reader.cc
    kitti_reader.cc
    fourseasons_reader.cc
    vloc_format.cc
    open_sequence.cc
    image_degradation.cc
  PUBLIC_DEPS vloc::geometry vloc::camera opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs opencv_calib3d yaml-cpp ZLIB::ZLIB)

vloc_add_test(NAME vloc_dataset_test
  SOURCES
    image_file_test.cc
    trajectory_io_test.cc
    stereo_rectifier_test.cc
    depth_test.cc
    sequence_test.cc
    vloc_format_test.cc
    euroc_reader_test.cc
    tum_reader_test.cc
    kitti_reader_test.cc
    fourseasons_reader_test.cc
    image_degradation_test.cc
  DEPS vloc::dataset vloc::testing opencv_imgproc opencv_imgcodecs yaml-cpp)

if(VLOC_FUZZERS_SUPPORTED)
  add_subdirectory(fuzz)
endif()
