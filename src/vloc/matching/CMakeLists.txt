# vloc_matching: descriptor matching (mutual nearest neighbour and ratio test; float descriptors
# by matrix product, binary ones by Hamming distance), the optional LighterGlue matcher for XFeat
# (run through the features module's InferenceBackend), projection search over a keypoint grid,
# the HPatches evaluation of matches (homography_eval.h) and ZNCC patch correlation along the rows
# of a rectified stereo pair (row_correlation.h).

vloc_add_library(matching
  SOURCES descriptor_matcher.cc keypoint_grid.cc projection_matcher.cc homography_eval.cc
    lighterglue_matcher.cc row_correlation.cc
  PUBLIC_DEPS vloc::util vloc::features opencv_core
  PRIVATE_DEPS Eigen3::Eigen)

vloc_add_test(NAME vloc_matching_test
  SOURCES descriptor_matcher_test.cc keypoint_grid_test.cc projection_matcher_test.cc
    orb_matching_test.cc homography_eval_test.cc lighterglue_matcher_test.cc
    row_correlation_test.cc
  DEPS vloc::matching vloc::testing opencv_imgcodecs opencv_imgproc)
if(TARGET vloc_matching_test AND VLOC_ONNXRUNTIME_LIB_DIR)
  set_target_properties(vloc_matching_test PROPERTIES BUILD_RPATH "${VLOC_ONNXRUNTIME_LIB_DIR}")
endif()

vloc_add_benchmark(NAME vloc_matching_benchmark
  SOURCES matching_benchmark.cc
  DEPS vloc::matching opencv_imgcodecs opencv_imgproc opencv_features2d)
