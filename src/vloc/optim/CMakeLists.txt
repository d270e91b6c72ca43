# Ceres cost functions, the SE(3) manifold, pose refinement and bundle adjustment. The only module
# that includes Ceres.
vloc_add_library(optim
  SOURCES pose_parameters.cc reprojection_costs.cc pose_refinement.cc bundle_adjustment.cc
  PUBLIC_DEPS vloc::geometry vloc::util Ceres::ceres Eigen3::Eigen)

vloc_add_test(NAME vloc_optim_test
  SOURCES reprojection_costs_test.cc pose_refinement_test.cc bundle_adjustment_test.cc
  DEPS vloc::optim)

vloc_add_benchmark(NAME vloc_optim_benchmark
  SOURCES optim_benchmark.cc
  DEPS vloc::optim)
