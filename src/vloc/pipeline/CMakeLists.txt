# vloc_pipeline: wires the algorithm modules over a sequence; the only module that owns threads.
vloc_add_library(pipeline
  SOURCES odometry_pipeline.cc odometry_config.cc readout_estimation.cc aligner.cc
          localizer_pipeline.cc frame_feed.cc fault_injection.cc
  PUBLIC_DEPS vloc::tracking vloc::localization vloc::map vloc::camera vloc::dataset vloc::geometry vloc::util
  PRIVATE_DEPS Threads::Threads)

vloc_add_test(NAME vloc_pipeline_test
  SOURCES odometry_config_test.cc odometry_pipeline_test.cc readout_estimation_test.cc aligner_test.cc
          localizer_pipeline_test.cc frame_feed_test.cc
          fault_injection_test.cc
  DEPS vloc::pipeline vloc::tracking_testing vloc::map vloc::testing opencv_imgcodecs opencv_imgproc)

# Single-threaded runs repeat bit for bit; threaded odometry stays near them (issue 16). Its own
# binary: it builds a prior map of the test scene, so it links the mapping module.
vloc_add_test(NAME vloc_pipeline_determinism_test
  SOURCES determinism_test.cc
  DEPS vloc::pipeline vloc::mapping vloc::features vloc::tracking_testing vloc::map)
