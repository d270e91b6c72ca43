# Dataset readers (EuRoC, KITTI, TUM RGB-D, 4Seasons, vloc's own format), the Sequence they
# return, and trajectory IO. OpenCV decodes and rectifies images; it stops at this module.
set(vloc_dataset_sources
  internal/text_parsing.cc
  trajectory_io.cc
  sequence.cc
  euroc_reader.cc
  tum_reader.cc
  kitti_reader.cc
  fourseasons_reader.cc
  vloc_format.cc
  open_sequence.cc)
# stereo_rectifier.cc and depth.cc are written by the camera helper; picked up once they exist.
foreach(optional_source stereo_rectifier.cc depth.cc)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${optional_source}")
    list(APPEND vloc_dataset_sources ${optional_source})
  endif()
endforeach()

vloc_add_library(dataset
  SOURCES ${vloc_dataset_sources}
  PUBLIC_DEPS vloc::geometry vloc::camera opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs opencv_calib3d yaml-cpp)

set(vloc_dataset_tests trajectory_io_test.cc)
foreach(optional_test stereo_rectifier_test.cc depth_test.cc)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${optional_test}")
    list(APPEND vloc_dataset_tests ${optional_test})
  endif()
endforeach()
vloc_add_test(NAME vloc_dataset_test
  SOURCES ${vloc_dataset_tests}
  DEPS vloc::dataset vloc::testing)
