// DepthToMeters on a synthetic image (exact values, invalid pixels, bad inputs) and on one real
// TUM RGB-D depth frame.

#include "vloc/dataset/depth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

TEST(DepthToMetersTest, ScalesValuesAndKeepsZeroInvalid) {
  cv::Mat raw(2, 3, CV_16UC1);
  const std::vector<uint16_t> values = {0, 5000, 12345, 65535, 1, 0};
  for (int i = 0; i < 6; ++i) raw.at<uint16_t>(i / 3, i % 3) = values[i];
  const auto meters = DepthToMeters(raw, kTumDepthScale);
  ASSERT_TRUE(meters.ok()) << meters.status().ToString();
  ASSERT_EQ(meters->type(), CV_32FC1);
  ASSERT_EQ(meters->size(), raw.size());
  for (int i = 0; i < 6; ++i) {
    EXPECT_FLOAT_EQ(meters->at<float>(i / 3, i % 3), static_cast<float>(values[i] / 5000.0));
  }
  EXPECT_EQ(meters->at<float>(0, 0), 0.0f);
  EXPECT_EQ(meters->at<float>(1, 2), 0.0f);
  // A different scale (e.g. 1000 units per metre, millimetres).
  EXPECT_FLOAT_EQ(DepthToMeters(raw, 1000.0)->at<float>(0, 1), 5.0f);
}

TEST(DepthToMetersTest, RejectsBadInput) {
  const cv::Mat raw = cv::Mat::ones(4, 4, CV_16UC1);
  EXPECT_EQ(DepthToMeters(cv::Mat(), 5000).status().code(), StatusCode::kInvalidArgument);
  const auto wrong_type = DepthToMeters(cv::Mat::ones(4, 4, CV_8UC1), 5000);
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_NE(wrong_type.status().message().find("CV_16UC1"), std::string::npos);
  EXPECT_FALSE(DepthToMeters(cv::Mat::ones(4, 4, CV_16UC3), 5000).ok());
  EXPECT_FALSE(DepthToMeters(raw, 0).ok());
  EXPECT_FALSE(DepthToMeters(raw, -5000).ok());
  EXPECT_FALSE(DepthToMeters(raw, std::numeric_limits<double>::quiet_NaN()).ok());
  EXPECT_FALSE(DepthToMeters(raw, std::numeric_limits<double>::infinity()).ok());
}

TEST(DepthToMetersTest, RealTumDepthIsInAPlausibleRange) {
  VLOC_DATA_OR_SKIP(path, "tum_rgbd_fr1_rpy/depth/1305031229.528784.png");
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(raw.empty()) << path;
  ASSERT_EQ(raw.type(), CV_16UC1);
  const auto meters = DepthToMeters(raw, kTumDepthScale);
  ASSERT_TRUE(meters.ok()) << meters.status().ToString();
  std::vector<float> valid;
  for (int v = 0; v < meters->rows; ++v) {
    for (int u = 0; u < meters->cols; ++u) {
      const float depth = meters->at<float>(v, u);
      EXPECT_EQ(depth == 0.0f, raw.at<uint16_t>(v, u) == 0);
      if (depth > 0) valid.push_back(depth);
    }
  }
  // A Kinect view of an office desk: most pixels measured, at 0.3-6 m.
  EXPECT_GT(valid.size(), meters->total() / 2);
  const auto [min, max] = std::minmax_element(valid.begin(), valid.end());
  EXPECT_GE(*min, 0.3f);
  EXPECT_LE(*max, 6.0f);
  std::sort(valid.begin(), valid.end());
  const float median = valid[valid.size() / 2];
  EXPECT_GT(median, 0.5f);
  EXPECT_LT(median, 4.0f);
}

}  // namespace
}  // namespace vloc
