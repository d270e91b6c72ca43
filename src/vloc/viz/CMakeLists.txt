# Plots for people: PNG line plots (OpenCV draws them; no OpenCV type in the headers).
vloc_add_library(viz
  SOURCES plot.cc trajectory_plots.cc
  PUBLIC_DEPS vloc::util vloc::geometry vloc::eval Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs)

vloc_add_test(NAME vloc_viz_test
  SOURCES plot_test.cc
  DEPS vloc::viz vloc::testing opencv_core opencv_imgcodecs)
