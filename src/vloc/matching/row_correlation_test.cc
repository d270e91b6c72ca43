#include "vloc/matching/row_correlation.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace vloc {
namespace {

cv::Mat Texture(int rows, int cols) {
  cv::Mat noise(rows, cols, CV_32F);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.2);
  cv::Mat image;
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  noise.convertTo(image, CV_8U);
  return image;
}

// right(x) = left(x + d) at an integer d: the scan peaks at d with a score of 1.
TEST(RowCorrelationTest, PeaksAtTheIntegerDisparity) {
  const cv::Mat left = Texture(60, 120);
  const int d = 9;
  cv::Mat right(left.size(), CV_8UC1, cv::Scalar(0));
  left.colRange(d, left.cols).copyTo(right.colRange(0, left.cols - d));
  RowZnccScan scan;
  ASSERT_TRUE(ScanRowZncc(left, right, 70, 30, 4, 0, 20, &scan));
  ASSERT_EQ(scan.first_disparity, 0);
  ASSERT_EQ(scan.last_disparity(), 20);
  const int best = scan.BestIndex();
  EXPECT_EQ(scan.first_disparity + best, d);
  EXPECT_NEAR(scan.scores[best], 1.0F, 1e-5F);
  EXPECT_GT(scan.left_stddev, 10.0F);
  EXPECT_TRUE(IsUniquePeak(scan.scores, best, 2, 0.05F));

  // The same values as float give the same scores.
  cv::Mat left_f, right_f;
  left.convertTo(left_f, CV_32F);
  right.convertTo(right_f, CV_32F);
  RowZnccScan scan_f;
  ASSERT_TRUE(ScanRowZncc(left_f, right_f, 70, 30, 4, 0, 20, &scan_f));
  EXPECT_EQ(scan_f.scores, scan.scores);
}

TEST(RowCorrelationTest, ClipsTheRangeToTheImageAndRejectsPatchesOutside) {
  const cv::Mat image = Texture(40, 80);
  RowZnccScan scan;
  EXPECT_FALSE(ScanRowZncc(image, image, 2, 20, 3, 0, 10, &scan));
  EXPECT_TRUE(scan.scores.empty());
  // u - d >= h: disparities up to u - h = 7.
  ASSERT_TRUE(ScanRowZncc(image, image, 10, 20, 3, -5, 30, &scan));
  EXPECT_EQ(scan.last_disparity(), 7);
  // u - d <= cols - 1 - h: disparities from u + h - (cols - 1) = -3 at u = 73.
  ASSERT_TRUE(ScanRowZncc(image, image, 73, 20, 3, -5, 30, &scan));
  EXPECT_EQ(scan.first_disparity, -3);
  // A flat image has no texture and no valid score.
  const cv::Mat flat(40, 80, CV_8UC1, cv::Scalar(90));
  ASSERT_TRUE(ScanRowZncc(flat, flat, 40, 20, 3, 0, 10, &scan));
  EXPECT_EQ(scan.left_stddev, 0.0F);
  for (const float s : scan.scores) EXPECT_EQ(s, -1.0F);
}

TEST(RowCorrelationTest, ParabolaFindsTheVertexAndRepeatsAreNotUnique) {
  // y = -(x - 0.3)^2 sampled at -1, 0, 1.
  const auto y = [](double x) { return -(x - 0.3) * (x - 0.3); };
  EXPECT_NEAR(ParabolaPeakOffset(y(-1), y(0), y(1)), 0.3, 1e-12);
  EXPECT_EQ(ParabolaPeakOffset(0.0, 0.0, 0.0), 0.0);  // flat: not concave
  EXPECT_EQ(ParabolaPeakOffset(1.0, 0.0, 1.0), 0.0);  // a minimum
  const std::vector<float> repeated = {0.1F, 0.95F, 0.2F, 0.1F, 0.93F, 0.3F};
  EXPECT_FALSE(IsUniquePeak(repeated, 1, 2, 0.05F));
  EXPECT_TRUE(IsUniquePeak(repeated, 1, 2, 0.01F));
  EXPECT_TRUE(IsUniquePeak(repeated, 1, 3, 0.05F));
}

}  // namespace
}  // namespace vloc
