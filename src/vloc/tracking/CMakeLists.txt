# vloc_tracking: ORB tracking for the odometry (paper Sec. III-A, III-C, III-D): frames with depth
# per keypoint (stereo matching or RGB-D), the local ORB map, the frame tracker, keyframe decision,
# the local mapper algorithm and tracking-loss recovery. Plain single-threaded classes; the
# pipeline module runs them on threads.
vloc_add_library(tracking
  SOURCES stereo_matcher.cc tracking_frame.cc local_map.cc frame_tracker.cc keyframe_decision.cc
          local_mapper.cc odometry_tracker.cc readout_fit.cc
  PUBLIC_DEPS vloc::util vloc::geometry vloc::features vloc::matching vloc::optim vloc::dataset
              opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc)

if(VLOC_BUILD_TESTS)
  # Test support: a ray-cast world of textured planes with exact depth (tracking and pipeline tests).
  vloc_add_library(tracking_testing
    SOURCES synthetic_scene.cc
    PUBLIC_DEPS vloc::dataset vloc::geometry opencv_core
    PRIVATE_DEPS opencv_imgproc)
endif()

vloc_add_test(NAME vloc_tracking_test
  SOURCES stereo_matcher_test.cc tracking_frame_test.cc local_map_test.cc keyframe_decision_test.cc
          merged_points_test.cc
          odometry_test.cc
  DEPS vloc::tracking vloc::tracking_testing vloc::testing opencv_imgproc)

# Latency and matches per frame of MatchStereo on the EuRoC excerpt (or $VLOC_STEREO_BENCH_SEQUENCE).
vloc_add_benchmark(NAME vloc_tracking_benchmark
  SOURCES stereo_matcher_benchmark.cc
  DEPS vloc::tracking vloc::dataset vloc::features opencv_imgproc)
