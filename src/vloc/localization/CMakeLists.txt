# Localization against the prior map: one image (or keyframe) with or without a pose prediction
# (projection matching and pose refinement; retrieval, 2D-3D matching, PnP with OpenCV's USAC
# RANSAC). Plain single-threaded functions; the pipeline runs them on the aligner thread.
vloc_add_library(localization
  SOURCES image_localizer.cc place_matcher.cc pnp_ransac.cc
  PUBLIC_DEPS vloc::map vloc::optim vloc::features vloc::camera vloc::geometry vloc::util Eigen3::Eigen
  PRIVATE_DEPS vloc::matching opencv_calib3d opencv_core)

vloc_add_test(NAME vloc_localization_test
  SOURCES image_localizer_test.cc place_matcher_test.cc pnp_ransac_test.cc
  DEPS vloc::localization vloc::map vloc::testing)
