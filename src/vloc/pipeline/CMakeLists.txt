# vloc_pipeline: wires the algorithm modules over a sequence; the only module that owns threads.
vloc_add_library(pipeline
  SOURCES odometry_pipeline.cc
  PUBLIC_DEPS vloc::tracking vloc::dataset vloc::geometry vloc::util
  PRIVATE_DEPS Threads::Threads)
