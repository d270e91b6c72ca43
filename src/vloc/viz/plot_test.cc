#include "vloc/viz/plot.h"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vloc/testing/test_data.h"
#include "vloc/viz/trajectory_plots.h"

namespace vloc::viz {
namespace {

// Bounding box of the pixels close to `color` (RGB), empty when there are none.
cv::Rect PixelsOfColor(const cv::Mat& image, const Color& color) {
  int x0 = image.cols, y0 = image.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - color.b) + std::abs(p[1] - color.g) + std::abs(p[2] - color.r) < 30) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
  }
  return x1 < 0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

int CountPixelsOfColor(const cv::Mat& image, const Color& color) {
  int count = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      count += std::abs(p[0] - color.b) + std::abs(p[1] - color.g) + std::abs(p[2] - color.r) < 30;
    }
  }
  return count;
}

TEST(NiceTicks, StepsOfOneTwoOrFive) {
  double step = 0.0;
  std::vector<double> ticks = NiceTicks(0.0, 1.0, 5, &step);
  EXPECT_DOUBLE_EQ(step, 0.2);
  ASSERT_EQ(ticks.size(), 6u);
  EXPECT_NEAR(ticks.back(), 1.0, 1e-12);
  ticks = NiceTicks(-0.37, 2.1, 8, &step);
  EXPECT_DOUBLE_EQ(step, 0.5);
  EXPECT_NEAR(ticks.front(), 0.0, 1e-12);
  EXPECT_NEAR(ticks.back(), 2.0, 1e-12);
  ticks = NiceTicks(1303.0, 1317.0, 7, &step);
  EXPECT_DOUBLE_EQ(step, 2.0);
  EXPECT_DOUBLE_EQ(ticks.front(), 1304.0);
}

TEST(WriteLinePlotPng, DrawsTheSeriesWithEqualAspect) {
  const std::string dir = vloc::testing::MakeTempDir("viz_plot");
  const std::string path = dir + "/square.png";
  Series square;
  square.color = {200, 10, 20};  // no label: no legend sample of this colour
  square.thickness_px = 3;
  square.points = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  Series wide;  // a 4 x 0 segment elsewhere, so the data range is not square
  wide.color = {10, 200, 20};
  wide.thickness_px = 3;
  wide.points = {{-2, 3}, {2, 3}};
  PlotOptions options;
  options.title = "test";
  options.equal_aspect = true;
  options.width_px = 900;
  options.height_px = 500;
  ASSERT_TRUE(WriteLinePlotPng(path, {square, wide}, options).ok());
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 900);
  EXPECT_EQ(image.rows, 500);
  const cv::Rect box = PixelsOfColor(image, square.color);
  ASSERT_GT(box.width, 20);
  // Equal aspect: the unit square is as tall as it is wide on screen, although the data range
  // is 4 x 3, and the 4-unit segment is four times as wide.
  EXPECT_NEAR(static_cast<double>(box.height) / box.width, 1.0, 0.05);
  const cv::Rect green = PixelsOfColor(image, wide.color);
  EXPECT_NEAR(static_cast<double>(green.width - 3) / (box.width - 3), 4.0, 0.1);
}

TEST(WriteLinePlotPng, ErrorPaths) {
  const std::string dir = vloc::testing::MakeTempDir("viz_errors");
  Series empty;
  empty.points = {{NAN, 1.0}};
  EXPECT_EQ(WriteLinePlotPng(dir + "/a.png", {empty}, {}).code(), StatusCode::kInvalidArgument);
  Series line;
  line.points = {{0, 0}, {1, 1}};
  const Status unwritable = WriteLinePlotPng(dir + "/no/such/folder/a.png", {line}, {});
  EXPECT_EQ(unwritable.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unwritable.message().find("no/such/folder/a.png"), std::string::npos);
  PlotOptions tiny;
  tiny.width_px = 10;
  EXPECT_EQ(WriteLinePlotPng(dir + "/b.png", {line}, tiny).code(), StatusCode::kInvalidArgument);
}

TEST(TrajectoryPlots, LargestExtentAxes) {
  Trajectory trajectory(3);
  trajectory[0].world_from_cam.translation = {0, 0, 0};
  trajectory[1].world_from_cam.translation = {2, 0.1, -1};
  trajectory[2].world_from_cam.translation = {1, 0.2, 3};
  EXPECT_EQ(LargestExtentAxes(trajectory), (std::pair<int, int>{0, 2}));
  trajectory[1].world_from_cam.translation = {0.1, 5, -1};
  EXPECT_EQ(LargestExtentAxes(trajectory), (std::pair<int, int>{1, 2}));
  EXPECT_EQ(LargestExtentAxes({}), (std::pair<int, int>{0, 1}));
}

TEST(TrajectoryPlots, WritesBothPictures) {
  const std::string dir = vloc::testing::MakeTempDir("viz_traj");
  Trajectory gt;
  for (int i = 0; i < 100; ++i) {
    StampedPose pose;
    pose.timestamp_s = 10.0 + 0.1 * i;
    pose.world_from_cam.translation = {std::cos(0.1 * i), std::sin(0.1 * i), 0.01 * i};
    gt.push_back(pose);
  }
  Trajectory est = gt;
  for (StampedPose& pose : est) pose.world_from_cam.translation.x() += 0.05;
  ASSERT_TRUE(WriteTrajectoryTopViewPng(dir + "/top.png", gt, est, "top view").ok());
  std::vector<double> stamps, errors;
  for (const StampedPose& pose : gt) {
    stamps.push_back(pose.timestamp_s);
    errors.push_back(0.01 + 0.005 * std::sin(pose.timestamp_s));
  }
  ErrorStatistics stats;
  stats.rmse = 0.012;
  stats.mean = 0.011;
  stats.median = 0.0105;
  ASSERT_TRUE(WriteErrorOverTimePng(dir + "/err.png", stamps, errors, stats, "error", "error [m]", "m").ok());
  EXPECT_FALSE(cv::imread(dir + "/top.png").empty());
  EXPECT_FALSE(cv::imread(dir + "/err.png").empty());
}

// A 10 m x 5 m run over 30,000 map points (more than are drawn) and one far outlier, which is
// clipped: otherwise the run would shrink to a few pixels.
TEST(MapTopView, DrawsPointsAndTrajectoriesAndClipsOutliers) {
  const std::string dir = vloc::testing::MakeTempDir("viz_map_top_view");
  Trajectory gt;
  for (int i = 0; i < 100; ++i) {
    StampedPose pose;
    pose.timestamp_s = 0.1 * i;
    pose.world_from_cam.translation = {0.1 * i, 0.05 * i + 0.5 * std::sin(0.2 * i), 0.0};
    gt.push_back(pose);
  }
  Trajectory est = gt;
  for (StampedPose& pose : est) pose.world_from_cam.translation.y() += 0.4;
  std::vector<Eigen::Vector3d> map_points;
  for (int i = 0; i < 250; ++i) {
    for (int j = 0; j < 120; ++j) map_points.emplace_back(-1.0 + 0.05 * i, -1.0 + 0.06 * j, 2.0);
  }
  map_points.emplace_back(1000.0, -800.0, 0.0);
  const std::string path = dir + "/run.png";
  ASSERT_TRUE(WriteMapTopViewPng(path, map_points, gt, {{"localized", est}}, "run").ok());
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1200);
  EXPECT_EQ(image.rows, 1000);
  // The 10 m estimate spans most of the 1,070 px wide plot area, two or more pixels thick.
  EXPECT_GT(CountPixelsOfColor(image, EstimateColor(0)), 1500);
  EXPECT_GT(PixelsOfColor(image, EstimateColor(0)).width, 700);
  EXPECT_GT(CountPixelsOfColor(image, {185, 185, 185}), 1000);  // the map's grey dots
  EXPECT_EQ(CountPixelsOfColor(image, EstimateColor(1)), 0);    // one estimate, one colour
}

TEST(MapTopView, ErrorPaths) {
  const std::string dir = vloc::testing::MakeTempDir("viz_map_top_view_errors");
  Trajectory gt(2);
  gt[1].world_from_cam.translation = {1.0, 0.0, 0.0};
  const Status unwritable = WriteMapTopViewPng(dir + "/no/such/folder/a.png", {}, gt, {}, "t");
  EXPECT_EQ(unwritable.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unwritable.message().find("no/such/folder/a.png"), std::string::npos);
  EXPECT_EQ(WriteMapTopViewPng(dir + "/a.png", {}, {}, {{"est", gt}}, "t").code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(WriteMapTopViewPng(dir + "/b.png", {}, gt, {}, "no map points, no estimate").ok());
}

}  // namespace
}  // namespace vloc::viz
