#include "vloc/mapping/patch_stereo.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace vloc {
namespace {

// Smoothed random texture: the right image is the left one shifted left by `disparity_px`
// (bilinear, so sub-pixel shifts are exact up to interpolation).
void MakePair(double disparity_px, cv::Mat* left, cv::Mat* right) {
  cv::Mat noise(240, 320, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  noise.convertTo(*left, CV_8U);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -disparity_px, 0, 1, 0);
  cv::Mat shifted;
  cv::warpAffine(noise, shifted, shift, noise.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  shifted.convertTo(*right, CV_8U);
}

std::vector<Keypoint> Grid() {
  std::vector<Keypoint> keypoints;
  for (int y = 30; y < 210; y += 20) {
    for (int x = 100; x < 300; x += 20) {
      Keypoint k;
      k.x = static_cast<float>(x);
      k.y = static_cast<float>(y);
      keypoints.push_back(k);
    }
  }
  return keypoints;
}

TEST(PatchStereoTest, RecoversASubPixelDisparity) {
  const double fx = 300.0, baseline = 0.1, disparity = 12.3;
  cv::Mat left, right;
  MakePair(disparity, &left, &right);
  const std::vector<Keypoint> keypoints = Grid();
  auto depth = PatchStereoDepth(left, right, keypoints, fx, baseline);
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  int found = 0;
  for (float z : *depth) {
    if (z <= 0) continue;
    ++found;
    EXPECT_NEAR(fx * baseline / z, disparity, 0.15);
  }
  EXPECT_GE(found, static_cast<int>(keypoints.size()) * 9 / 10);
}

TEST(PatchStereoTest, RejectsTexturelessPatchesAndBadInput) {
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  auto depth = PatchStereoDepth(flat, flat, Grid(), 300.0, 0.1);
  ASSERT_TRUE(depth.ok());
  for (float z : *depth) EXPECT_EQ(z, 0.0F);
  EXPECT_FALSE(PatchStereoDepth(flat, cv::Mat(100, 100, CV_8UC1), Grid(), 300.0, 0.1).ok());
  EXPECT_FALSE(PatchStereoDepth(flat, flat, Grid(), 0.0, 0.1).ok());
  PatchStereoOptions bad;
  bad.half_window = 0;
  EXPECT_FALSE(PatchStereoDepth(flat, flat, Grid(), 300.0, 0.1, bad).ok());
}

}  // namespace
}  // namespace vloc
