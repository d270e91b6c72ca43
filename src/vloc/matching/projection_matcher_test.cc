#include "vloc/matching/projection_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vloc {
namespace {

// A train set of ORB-like keypoints with random 32-byte descriptors.
FeatureSet RandomBinaryFeatures(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> x(0.0F, 640.0F);
  std::uniform_real_distribution<float> y(0.0F, 480.0F);
  std::uniform_int_distribution<int> byte(0, 255);
  FeatureSet features;
  features.descriptor_type = DescriptorType::kBinary;
  features.model = "orb";
  features.descriptors.create(n, 32, CV_8U);
  for (int i = 0; i < n; ++i) {
    Keypoint kp;
    kp.x = x(rng);
    kp.y = y(rng);
    features.keypoints.push_back(kp);
    for (int k = 0; k < 32; ++k) features.descriptors.at<uchar>(i, k) = static_cast<uchar>(byte(rng));
  }
  return features;
}

// Two keypoints at (100, 100) and (300, 100) with given descriptors, octaves 0.
FeatureSet TwoKeypoints(const cv::Mat& descriptors, int octave_a = 0, int octave_b = 0) {
  FeatureSet features;
  features.descriptor_type = descriptors.type() == CV_8U ? DescriptorType::kBinary
                                                         : DescriptorType::kFloat;
  Keypoint a;
  a.x = 100;
  a.y = 100;
  a.octave = octave_a;
  Keypoint b = a;
  b.x = 300;
  b.octave = octave_b;
  features.keypoints = {a, b};
  features.descriptors = descriptors;
  return features;
}

TEST(ProjectionMatchOptionsTest, Validates) {
  EXPECT_TRUE(ProjectionMatchOptions().Validate().ok());
  const auto invalid = [](auto mutate) {
    ProjectionMatchOptions o;
    mutate(o);
    return !o.Validate().ok();
  };
  EXPECT_TRUE(invalid([](ProjectionMatchOptions& o) { o.radius_px = 0; }));
  EXPECT_TRUE(invalid([](ProjectionMatchOptions& o) { o.scale_factor = 0.9F; }));
  EXPECT_TRUE(invalid([](ProjectionMatchOptions& o) { o.octaves_below = -1; }));
  EXPECT_TRUE(invalid([](ProjectionMatchOptions& o) { o.ratio = 0; }));
  EXPECT_TRUE(invalid([](ProjectionMatchOptions& o) { o.max_distance = -1; }));
}

// Queries are noisy copies of known train descriptors, predicted a few pixels off: every one is
// found; predicted far away, none is.
TEST(ProjectionMatcherTest, FindsKnownKeypointsNearTheirPrediction) {
  std::mt19937 rng(11);
  const FeatureSet train = RandomBinaryFeatures(1500, rng);
  const KeypointGrid grid(train.keypoints, 16.0F);
  std::uniform_int_distribution<int> pick(0, 1499);
  std::uniform_real_distribution<float> offset(-9.0F, 9.0F);
  std::uniform_int_distribution<int> bit(0, 255);
  cv::Mat query(200, 32, CV_8U);
  std::vector<ProjectedPoint> near;
  std::vector<ProjectedPoint> far;
  std::vector<int> truth;
  for (int i = 0; i < 200; ++i) {
    const int j = pick(rng);
    truth.push_back(j);
    train.descriptors.row(j).copyTo(query.row(i));
    for (int k = 0; k < 10; ++k) {
      const int b = bit(rng);
      query.at<uchar>(i, b / 8) ^= 1 << (b % 8);
    }
    near.push_back({train.keypoints[j].x + offset(rng), train.keypoints[j].y + offset(rng), -1});
    far.push_back({train.keypoints[j].x + 40.0F, train.keypoints[j].y, -1});
  }
  ProjectionMatchOptions options;
  options.unique_train = false;  // `pick` may choose a keypoint twice
  const Result<std::vector<Match>> matches = MatchByProjection(query, near, train, grid, options);
  ASSERT_TRUE(matches.ok()) << matches.status().ToString();
  ASSERT_EQ(matches->size(), 200U);
  for (const Match& m : *matches) {
    EXPECT_EQ(m.train, truth[m.query]);
    EXPECT_LE(m.distance, 10.0F);
  }
  const Result<std::vector<Match>> none = MatchByProjection(query, far, train, grid, options);
  ASSERT_TRUE(none.ok());
  for (const Match& m : *none) EXPECT_NE(m.train, truth[m.query]);
}

// Radius 15 at octave 0 grows to 15 * 1.2^3 = 25.9 px at octave 3.
TEST(ProjectionMatcherTest, RadiusScalesWithThePredictedOctave) {
  std::mt19937 rng(12);
  FeatureSet train = RandomBinaryFeatures(1, rng);
  train.keypoints[0] = Keypoint();
  train.keypoints[0].x = 100;
  train.keypoints[0].y = 100;
  train.keypoints[0].octave = 3;
  const KeypointGrid grid(train.keypoints, 10.0F);
  const cv::Mat query = train.descriptors.clone();
  const ProjectionMatchOptions options;
  Result<std::vector<Match>> matches =
      MatchByProjection(query, {{120.0F, 100.0F, 3}}, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_EQ(matches->size(), 1U);
  matches = MatchByProjection(query, {{120.0F, 100.0F, -1}}, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
  matches = MatchByProjection(query, {{130.0F, 100.0F, 3}}, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
}

TEST(ProjectionMatcherTest, OnlyNearbyOctavesAreCandidates) {
  std::mt19937 rng(13);
  FeatureSet train = RandomBinaryFeatures(1, rng);
  train.keypoints[0].octave = 5;
  const KeypointGrid grid(train.keypoints, 10.0F);
  const cv::Mat query = train.descriptors.clone();
  const ProjectedPoint at{train.keypoints[0].x, train.keypoints[0].y, 2};
  ProjectionMatchOptions options;
  Result<std::vector<Match>> matches = MatchByProjection(query, {at}, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
  options.octaves_above = 3;
  matches = MatchByProjection(query, {at}, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_EQ(matches->size(), 1U);
}

// Both keypoints inside the radius: distances 1 and 1 (tie), then 1 and 40 bits.
TEST(ProjectionMatcherTest, RatioTestBetweenBestAndSecondBest) {
  cv::Mat descriptors(2, 32, CV_8U, cv::Scalar(0));
  descriptors.at<uchar>(0, 0) = 0x01;
  descriptors.at<uchar>(1, 0) = 0x02;
  const FeatureSet train = TwoKeypoints(descriptors);
  const KeypointGrid grid(train.keypoints, 10.0F);
  const cv::Mat query(1, 32, CV_8U, cv::Scalar(0));
  ProjectionMatchOptions options;
  options.radius_px = 150.0F;
  const std::vector<ProjectedPoint> at = {{200.0F, 100.0F, -1}};
  Result<std::vector<Match>> matches = MatchByProjection(query, at, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
  options.ratio = 1.0F;
  matches = MatchByProjection(query, at, train, grid, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].train, 0);  // tie: lowest index

  descriptors.row(1).setTo(0x0F);
  descriptors.at<uchar>(1, 5) = 0xFF;  // 31 * 4 + 8 = 132 bits from the query
  const FeatureSet distinct = TwoKeypoints(descriptors);
  options.ratio = 0.8F;
  matches = MatchByProjection(query, at, distinct, grid, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].train, 0);
  EXPECT_EQ((*matches)[0].distance, 1.0F);
  options.max_distance = 0.5F;
  matches = MatchByProjection(query, at, distinct, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
}

TEST(ProjectionMatcherTest, EachTrainKeypointGoesToItsNearestQuery) {
  cv::Mat descriptors(2, 32, CV_8U, cv::Scalar(0));
  descriptors.row(1).setTo(0xFF);
  const FeatureSet train = TwoKeypoints(descriptors);
  const KeypointGrid grid(train.keypoints, 10.0F);
  cv::Mat query(2, 32, CV_8U, cv::Scalar(0));
  query.at<uchar>(0, 0) = 0x07;  // 3 bits from train 0
  query.at<uchar>(1, 0) = 0x01;  // 1 bit from train 0
  const std::vector<ProjectedPoint> at = {{101.0F, 100.0F, -1}, {99.0F, 100.0F, -1}};
  ProjectionMatchOptions options;
  Result<std::vector<Match>> matches = MatchByProjection(query, at, train, grid, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].query, 1);
  options.unique_train = false;
  matches = MatchByProjection(query, at, train, grid, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_EQ(matches->size(), 2U);
}

TEST(ProjectionMatcherTest, FloatDescriptorsUseL2) {
  cv::Mat descriptors = (cv::Mat_<float>(2, 3) << 1, 0, 0, 0, 1, 0);
  const FeatureSet train = TwoKeypoints(descriptors);
  const KeypointGrid grid(train.keypoints, 10.0F);
  const cv::Mat query = (cv::Mat_<float>(2, 3) << 0, 0.8F, 0.6F, 0.6F, 0.8F, 0);
  const std::vector<ProjectedPoint> at = {{290.0F, 100.0F, -1}, {100.0F, 100.0F, -1}};
  ProjectionMatchOptions options;
  options.max_distance = 1.0F;
  const Result<std::vector<Match>> matches = MatchByProjection(query, at, train, grid, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 2U);
  EXPECT_EQ((*matches)[0].train, 1);
  EXPECT_NEAR((*matches)[0].distance, std::sqrt(0.04F + 0.36F), 1e-5);
  EXPECT_EQ((*matches)[1].train, 0);
  EXPECT_NEAR((*matches)[1].distance, std::sqrt(0.16F + 0.64F), 1e-5);
}

TEST(ProjectionMatcherTest, RejectsInconsistentInputs) {
  std::mt19937 rng(14);
  const FeatureSet train = RandomBinaryFeatures(10, rng);
  const KeypointGrid grid(train.keypoints, 10.0F);
  const KeypointGrid other({}, 10.0F);
  const cv::Mat query = train.descriptors.rowRange(0, 2).clone();
  const std::vector<ProjectedPoint> two(2);
  const ProjectionMatchOptions options;
  EXPECT_EQ(MatchByProjection(query, {ProjectedPoint()}, train, grid, options).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(MatchByProjection(query, two, train, other, options).ok());
  EXPECT_FALSE(MatchByProjection(cv::Mat(2, 32, CV_32F, 0.0F), two, train, grid, options).ok());
  EXPECT_FALSE(MatchByProjection(cv::Mat(2, 16, CV_8U, cv::Scalar(0)), two, train, grid, options).ok());
  ProjectionMatchOptions bad;
  bad.radius_px = -1.0F;
  EXPECT_FALSE(MatchByProjection(query, two, train, grid, bad).ok());
  EXPECT_TRUE(MatchByProjection(query, two, train, grid, options).ok());
}

}  // namespace
}  // namespace vloc
