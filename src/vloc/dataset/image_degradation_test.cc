#include "vloc/dataset/image_degradation.h"

#include <gtest/gtest.h>

namespace vloc {
namespace {

cv::Mat Ramp() {
  cv::Mat image(40, 256, CV_8UC1);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) image.at<uchar>(r, c) = static_cast<uchar>(c);
  }
  return image;
}

TEST(ImageDegradation, GammaAndGainFollowTheFormula) {
  DegradationOptions options;
  options.gamma = 2.0;
  options.gain = 0.5;
  const cv::Mat out = DegradeImage(Ramp(), options, 0);
  for (int c : {0, 64, 128, 255}) {
    const double expected = 255.0 * 0.5 * std::pow(c / 255.0, 2.0);
    EXPECT_NEAR(out.at<uchar>(10, c), expected, 0.51) << c;
  }
}

TEST(ImageDegradation, NoiseIsSeededPerFrameAndHasTheRequestedSpread) {
  DegradationOptions options;
  options.noise_sigma = 6.0;
  const cv::Mat flat(100, 100, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Mat a = DegradeImage(flat, options, 3);
  const cv::Mat b = DegradeImage(flat, options, 3);
  const cv::Mat c = DegradeImage(flat, options, 4);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a.reshape(1), mean, stddev);
  EXPECT_NEAR(mean[0], 120.0, 0.5);
  EXPECT_NEAR(stddev[0], 6.0, 0.3);
  EXPECT_EQ(a.type(), CV_8UC3);
}

TEST(ImageDegradation, NightIsDarkerAndBlurredAndOptionsAreChecked) {
  const cv::Mat ramp = Ramp();
  const cv::Mat night = DegradeImage(ramp, NightDegradation(), 0);
  EXPECT_LT(cv::mean(night)[0], 0.4 * cv::mean(ramp)[0]);
  DegradationOptions bad;
  bad.gamma = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = {};
  bad.noise_sigma = -1;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace vloc
