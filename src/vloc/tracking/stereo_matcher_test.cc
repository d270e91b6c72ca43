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

// `band_disparities[k]` is the disparity of the k-th horizontal band of the image: the right
// image is the left one with each band shifted left by its disparity, right(x) = left(x + d)
// (bilinear, so sub-pixel shifts are planted exactly up to interpolation).
cv::Mat PlantDisparities(const cv::Mat& left, const std::vector<double>& band_disparities) {
  cv::Mat right(left.size(), left.type());
  const int bands = static_cast<int>(band_disparities.size());
  for (int k = 0; k < bands; ++k) {
    cv::Mat shifted;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, band_disparities[k], 0, 1, 0);
    cv::warpAffine(left, shifted, shift, left.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    const cv::Range rows(k * left.rows / bands, (k + 1) * left.rows / bands);
    shifted.rowRange(rows).copyTo(right.rowRange(rows));
  }
  return right;
}

struct DisparityErrors {
  int matches = 0;
  std::vector<double> errors_px;  // sorted
};

// Errors of the matched keypoints' disparities against the planted band disparities, skipping
// keypoints within `margin` rows of a band border (their patches see both bands).
DisparityErrors Errors(const FeatureSet& left, const StereoMatchResult& result, int rows,
                       const std::vector<double>& band_disparities, double fx, double baseline,
                       int margin) {
  DisparityErrors out;
  const int bands = static_cast<int>(band_disparities.size());
  for (size_t i = 0; i < left.size(); ++i) {
    if (result.depth_m[i] <= 0.0F) continue;
    ++out.matches;
    const float y = left.keypoints[i].y;
    const int band = std::min(bands - 1, static_cast<int>(y * bands / rows));
    const double top = static_cast<double>(band) * rows / bands;
    const double bottom = static_cast<double>(band + 1) * rows / bands;
    if ((band > 0 && y < top + margin) || (band < bands - 1 && y > bottom - margin)) continue;
    const double disparity = left.keypoints[i].x - result.right_u[i];
    // Depth and right coordinate agree (paper eq. 3).
    EXPECT_NEAR(result.depth_m[i], fx * baseline / disparity, 1e-3 * result.depth_m[i]);
    out.errors_px.push_back(std::abs(disparity - band_disparities[band]));
  }
  std::sort(out.errors_px.begin(), out.errors_px.end());
  return out;
}

TEST(StereoMatcherTest, RecoversPlantedSubpixelDisparities) {
  const cv::Mat left = TexturedImage();
  const FeatureSet fl = Extract(left);
  const double fx = 500.0;
  const double baseline = 0.1;
  for (const std::vector<double>& planted :
       {std::vector<double>{12.35}, std::vector<double>{3.6, 20.7, 8.0, 31.25}}) {
    const cv::Mat right = PlantDisparities(left, planted);
    const FeatureSet fr = Extract(right);
    auto result = MatchStereo(left, right, fl, fr, fx, baseline);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    const DisparityErrors e = Errors(fl, *result, left.rows, planted, fx, baseline, 16);
    EXPECT_GT(e.matches, static_cast<int>(fl.size() / 2)) << planted.size() << " bands";
    ASSERT_GT(e.errors_px.size(), 100U);
    // Refined on each keypoint's pyramid level, so a coarse octave's error is a fraction of its
    // level's pixel. The texture repeats a few corners far apart along a row, whose true match
    // may not be detected: measured at most 3 gross errors in a pair (of about 600 matches).
    EXPECT_LT(e.errors_px[e.errors_px.size() / 2], 0.15) << planted.size() << " bands";
    EXPECT_LT(e.errors_px[e.errors_px.size() * 9 / 10], 0.4) << planted.size() << " bands";
    const auto gross = e.errors_px.end() - std::lower_bound(e.errors_px.begin(),
                                                              e.errors_px.end(), 1.5);
    EXPECT_LE(gross, static_cast<long>(e.errors_px.size() / 100)) << planted.size() << " bands";
  }
}

struct RepeatedTextureOutcome {
  int unique_texture_matches = 0;
  int repeated_texture_keypoints = 0;
  int repeated_texture_matches = 0;
  int wrong = 0;  // off by more than a pixel, i.e. by a period
  int ambiguous = 0;
};

RepeatedTextureOutcome MatchRepeatedTexture(const StereoMatchOptions& options) {
  const cv::Mat texture = TexturedImage();
  cv::Mat left = texture.clone();
  const int period = 40;
  const int repeated_from_row = left.rows / 2;
  for (int x = period; x + period <= left.cols; x += period) {
    texture(cv::Rect(0, repeated_from_row, period, left.rows - repeated_from_row))
        .copyTo(left(cv::Rect(x, repeated_from_row, period, left.rows - repeated_from_row)));
  }
  const double disparity = 10.4;
  const cv::Mat right = PlantDisparities(left, {disparity});
  const FeatureSet fl = Extract(left);
  const FeatureSet fr = Extract(right);
  auto result = MatchStereo(left, right, fl, fr, 500.0, 0.1, options);
  EXPECT_TRUE(result.ok());
  RepeatedTextureOutcome out;
  if (!result.ok()) return out;
  out.ambiguous = result->stats.ambiguous;
  for (size_t i = 0; i < fl.size(); ++i) {
    const bool repeated = fl.keypoints[i].y > repeated_from_row + 20;
    out.repeated_texture_keypoints += repeated ? 1 : 0;
    if (result->depth_m[i] <= 0.0F) continue;
    out.repeated_texture_matches += repeated ? 1 : 0;
    if (std::abs(fl.keypoints[i].x - result->right_u[i] - disparity) > 1.0) ++out.wrong;
    if (fl.keypoints[i].y < repeated_from_row - 20) ++out.unique_texture_matches;
  }
  return out;
}

// Identical tiles repeated along the rows: every tile's corners have nearly the same descriptor
// in every tile of the right image (up to the pyramid's resampling), so a descriptor match there
// is a guess among periods. The ratio test, the mutual check and the competitors' correlation
// must reject those guesses, while the unique texture above still matches. What is left are
// corners whose true match and all but one copy went undetected: measured 9.
TEST(StereoMatcherTest, RejectsMatchesOnRepeatedTexture) {
  const RepeatedTextureOutcome checked = MatchRepeatedTexture(StereoMatchOptions());
  EXPECT_GT(checked.repeated_texture_keypoints, 100);
  EXPECT_GT(checked.ambiguous, checked.repeated_texture_keypoints / 4);
  EXPECT_GT(checked.unique_texture_matches, 150);
  EXPECT_LE(checked.wrong, 12) << "matches off by a period";
  // The nearest descriptor alone takes many wrong periods.
  StereoMatchOptions unchecked;
  unchecked.ratio = 1.0F;
  unchecked.mutual = false;
  unchecked.zncc_margin = 0.0F;
  unchecked.min_zncc = -0.99F;
  const RepeatedTextureOutcome nearest = MatchRepeatedTexture(unchecked);
  EXPECT_GT(nearest.wrong, 5 * checked.wrong);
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
  // Bad options, each on its own.
  const std::vector<void (*)(StereoMatchOptions*)> breakers = {
      [](StereoMatchOptions* o) { o->half_window_px = 0; },
      [](StereoMatchOptions* o) { o->search_px = 0; },
      [](StereoMatchOptions* o) { o->max_hamming_bits = 0; },
      [](StereoMatchOptions* o) { o->max_hamming_bits = 257; },
      [](StereoMatchOptions* o) { o->ratio = 0.0F; },
      [](StereoMatchOptions* o) { o->ratio = 1.5F; },
      [](StereoMatchOptions* o) { o->min_zncc = 1.5F; },
      [](StereoMatchOptions* o) { o->max_scale_ratio = 0.9F; },
      [](StereoMatchOptions* o) { o->row_tolerance_sigmas = 0.0F; },
      [](StereoMatchOptions* o) { o->min_depth_m = 0.0; },
      [](StereoMatchOptions* o) { o->min_patch_stddev = -1.0F; },
      [](StereoMatchOptions* o) { o->min_disparity_px = -1.0F; },
  };
  EXPECT_TRUE(StereoMatchOptions().Validate().ok());
  for (size_t k = 0; k < breakers.size(); ++k) {
    StereoMatchOptions bad;
    breakers[k](&bad);
    EXPECT_FALSE(bad.Validate().ok()) << "breaker " << k;
    EXPECT_FALSE(MatchStereo(left, left, features, features, 500, 0.1, bad).ok()) << k;
  }
  // Float descriptors are not ORB's.
  FeatureSet learned = features;
  learned.descriptor_type = DescriptorType::kFloat;
  EXPECT_FALSE(MatchStereo(left, left, learned, features, 500, 0.1).ok());
  EXPECT_FALSE(MatchStereo(left, left, features, features, -500, 0.1).ok());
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
