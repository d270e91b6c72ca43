#include "vloc/tracking/stereo_matcher.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <vector>

#include "vloc/dataset/open_sequence.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/testing/test_data.h"
#include "vloc/tracking/synthetic_scene.h"
#include "vloc/tracking/tracking_frame.h"

namespace vloc::tracking {
namespace {

cv::Mat TexturedImage() {
  testing::SyntheticScene scene(testing::SyntheticCamera{});
  cv::Mat gray;
  cv::Mat depth;
  scene.Render(Rigid3d(), &gray, &depth);
  return gray;
}

FeatureSet Extract(const cv::Mat& image) {
  OrbExtractorOptions options;
  options.num_features = 1000;
  auto extractor = OrbExtractor::Create(options);
  EXPECT_TRUE(extractor.ok());
  auto features = extractor->Extract(image);
  EXPECT_TRUE(features.ok());
  return *features;
}

// right(x) = left(x + d): every point appears d pixels to the left in the right image.
TEST(StereoMatcherTest, RecoversKnownSubpixelDisparityOfShiftedImage) {
  const cv::Mat left = TexturedImage();
  for (const double disparity : {8.0, 12.35, 20.7}) {
    cv::Mat right;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, disparity, 0, 1, 0);
    cv::warpAffine(left, right, shift, left.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    const FeatureSet fl = Extract(left);
    const FeatureSet fr = Extract(right);
    const double fx = 500.0;
    const double baseline = 0.1;
    auto result = MatchStereo(left, right, fl, fr, fx, baseline);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_GT(result->num_matches, static_cast<int>(fl.size() / 2)) << "disparity " << disparity;
    std::vector<double> errors;
    for (size_t i = 0; i < fl.size(); ++i) {
      if (result->depth_m[i] <= 0.0F) continue;
      errors.push_back(std::abs((fl.keypoints[i].x - result->right_u[i]) - disparity));
      // Depth and right coordinate agree (paper eq. 3).
      EXPECT_NEAR(result->depth_m[i], fx * baseline / (fl.keypoints[i].x - result->right_u[i]),
                  1e-3);
    }
    ASSERT_FALSE(errors.empty());
    std::sort(errors.begin(), errors.end());
    // Refinement runs on each keypoint's pyramid level (as ORB-SLAM's), so coarse octaves are
    // refined to a fraction of their level's pixel only: measured median 0.24-0.49 px, p90 0.86.
    EXPECT_LT(errors[errors.size() / 2], 0.6) << "median disparity error, d = " << disparity;
    EXPECT_LT(errors[errors.size() * 9 / 10], 1.0) << "90th percentile, d = " << disparity;
  }
}

TEST(StereoMatcherTest, RenderedStereoPairGivesTrueDepth) {
  testing::SyntheticScene scene(testing::SyntheticCamera{});
  const Frame frame = scene.MakeFrame(0, 0.0, Rigid3d(), SensorType::kStereo);
  cv::Mat gray;
  cv::Mat depth;
  scene.Render(Rigid3d(), &gray, &depth);
  const FeatureSet fl = Extract(frame.left);
  const FeatureSet fr = Extract(frame.right);
  auto result = MatchStereo(frame.left, frame.right, fl, fr, 500.0, 0.1);
  ASSERT_TRUE(result.ok());
  int good = 0;
  int matched = 0;
  for (size_t i = 0; i < fl.size(); ++i) {
    if (result->depth_m[i] <= 0.0F) continue;
    ++matched;
    const float truth = depth.at<float>(static_cast<int>(std::lround(fl.keypoints[i].y)),
                                        static_cast<int>(std::lround(fl.keypoints[i].x)));
    if (std::abs(result->depth_m[i] - truth) < 0.03 * truth) ++good;
  }
  EXPECT_GT(matched, 300);
  EXPECT_GT(good, 0.75 * matched) << "depths within 3 % of the rendered depth (measured 79 %)";
}

TEST(StereoMatcherTest, RejectsBadInput) {
  const cv::Mat left = TexturedImage();
  const FeatureSet features = Extract(left);
  cv::Mat small(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(MatchStereo(left, small, features, features, 500, 0.1).ok());
  cv::Mat color;
  cv::cvtColor(left, color, cv::COLOR_GRAY2BGR);
  EXPECT_FALSE(MatchStereo(color, color, features, features, 500, 0.1).ok());
  EXPECT_FALSE(MatchStereo(left, left, features, features, 500, 0.0).ok());
  StereoMatchOptions bad;
  bad.sad_half_window_px = 0;
  EXPECT_FALSE(bad.Validate().ok());
  EXPECT_FALSE(MatchStereo(left, left, features, features, 500, 0.1, bad).ok());
  // No features: no matches, no error.
  auto empty = MatchStereo(left, left, FeatureSet{}, features, 500, 0.1);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->num_matches, 0);
}

// The real rectified EuRoC pair: plenty of stereo depths, in the range of the Vicon room, from
// a baseline that agrees with the calibration's (about 11 cm).
TEST(StereoMatcherTest, EurocRectifiedPairHasPlausibleDepths) {
  VLOC_DATA_OR_SKIP(dir, "euroc_v1_01_micro");
  auto sequence = OpenSequence(dir);
  ASSERT_TRUE(sequence.ok()) << sequence.status().ToString();
  EXPECT_NEAR(sequence->calibration().baseline_m, 0.110, 0.005);
  auto frame = sequence->LoadFrame(0);
  ASSERT_TRUE(frame.ok());
  FrameBuilderOptions options;
  options.orb.num_features = 1200;
  auto builder = FrameBuilder::Create(options, sequence->calibration(), SensorType::kStereo);
  ASSERT_TRUE(builder.ok()) << builder.status().ToString();
  auto tf = builder->Build(*frame);
  ASSERT_TRUE(tf.ok()) << tf.status().ToString();
  std::vector<float> depths;
  for (size_t i = 0; i < tf->size(); ++i) {
    if (tf->has_depth(i)) depths.push_back(tf->depth_m[i]);
  }
  EXPECT_GT(depths.size(), tf->size() / 3);
  std::sort(depths.begin(), depths.end());
  const float median = depths[depths.size() / 2];
  EXPECT_GT(median, 1.5F);
  EXPECT_LT(median, 8.0F);
  // Stereo is symmetric: matching the flipped pair (right as left, mirrored) gives the same
  // depth distribution within a few per cent.
  cv::Mat left_flipped;
  cv::Mat right_flipped;
  cv::flip(frame->right, left_flipped, 1);
  cv::flip(frame->left, right_flipped, 1);
  const FeatureSet fl = Extract(left_flipped);
  const FeatureSet fr = Extract(right_flipped);
  const auto& k = sequence->calibration().camera;
  auto flipped = MatchStereo(left_flipped, right_flipped, fl, fr, k.fx(),
                             sequence->calibration().baseline_m);
  ASSERT_TRUE(flipped.ok());
  std::vector<float> flipped_depths;
  for (const float d : flipped->depth_m) {
    if (d > 0.0F) flipped_depths.push_back(d);
  }
  ASSERT_GT(flipped_depths.size(), 100U);
  std::sort(flipped_depths.begin(), flipped_depths.end());
  EXPECT_NEAR(flipped_depths[flipped_depths.size() / 2], median, 0.1 * median);
}

}  // namespace
}  // namespace vloc::tracking
