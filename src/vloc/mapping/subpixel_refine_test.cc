#include "vloc/mapping/subpixel_refine.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace vloc {
namespace {

// Smoothed random texture and the same texture shifted by (sx, sy) (bilinear warp, brighter
// and with more contrast, so the alignment must also absorb gain and bias).
void MakeShiftedPair(double sx, double sy, cv::Mat* reference, cv::Mat* target) {
  cv::Mat noise(160, 200, CV_32F);
  cv::RNG rng(11);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 40, 200, cv::NORM_MINMAX);
  noise.convertTo(*reference, CV_8U);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, sx, 0, 1, sy);
  cv::Mat shifted;
  cv::warpAffine(noise, shifted, shift, noise.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  shifted.convertTo(*target, CV_8U, 1.2, 10);
}

TEST(SubpixelRefineTest, RecoversAKnownSubPixelShift) {
  const double sx = 1.37, sy = -0.62;
  cv::Mat reference, target;
  MakeShiftedPair(sx, sy, &reference, &target);
  const SubpixelOptions options;
  int aligned = 0, total = 0;
  double sum_sq = 0;
  for (int y = 30; y < 130; y += 10) {
    for (int x = 30; x < 170; x += 10) {
      ++total;
      // The guess is the whole-pixel position a detector would give, off by up to a pixel.
      const cv::Point2d guess(x + std::round(sx) + (x % 20 == 0 ? 1 : 0), y + std::round(sy));
      const SubpixelAlignment a = AlignPatch(reference, cv::Point2d(x, y), target, guess, options);
      if (!a.ok) continue;
      ++aligned;
      const double ex = a.position_px.x - (x + sx), ey = a.position_px.y - (y + sy);
      sum_sq += ex * ex + ey * ey;
      EXPECT_NEAR(a.position_px.x, x + sx, 0.15) << x << "," << y;
      EXPECT_NEAR(a.position_px.y, y + sy, 0.15) << x << "," << y;
      EXPECT_GT(a.score, 0.95);
    }
  }
  EXPECT_GE(aligned, total * 9 / 10);
  EXPECT_LT(std::sqrt(sum_sq / aligned), 0.05);
}

// A target zoomed by 25 % about a point (forward motion): given the scale, every patch aligns to
// its true position; translation-only alignment (scale 1) aligns fewer, less precisely.
TEST(SubpixelRefineTest, AlignsAtAGivenScale) {
  cv::Mat reference, unused;
  MakeShiftedPair(0, 0, &reference, &unused);
  const double scale = 1.25;
  const cv::Point2d center(100.3, 80.6);
  // target(p) = reference(center + (p - center) / scale)
  const cv::Mat zoom = (cv::Mat_<double>(2, 3) << scale, 0, center.x * (1 - scale), 0, scale, center.y * (1 - scale));
  cv::Mat target;
  cv::warpAffine(reference, target, zoom, reference.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const SubpixelOptions options;
  auto evaluate = [&](double given_scale, int* aligned, double* rms) {
    *aligned = 0;
    double sum_sq = 0;
    for (int y = 50; y <= 110; y += 10) {
      for (int x = 60; x <= 140; x += 10) {
        const cv::Point2d truth = center + scale * (cv::Point2d(x, y) - center);
        const cv::Point2d guess(std::round(truth.x), std::round(truth.y));
        const SubpixelAlignment a = AlignPatch(reference, cv::Point2d(x, y), target, guess, options, given_scale);
        if (!a.ok) continue;
        ++*aligned;
        const cv::Point2d e = a.position_px - truth;
        sum_sq += e.dot(e);
      }
    }
    *rms = *aligned ? std::sqrt(sum_sq / *aligned) : 1e9;
  };
  int aligned_scaled = 0, aligned_plain = 0;
  double rms_scaled = 0, rms_plain = 0;
  evaluate(scale, &aligned_scaled, &rms_scaled);
  evaluate(1.0, &aligned_plain, &rms_plain);
  EXPECT_EQ(aligned_scaled, 63);  // 9 x 7 patches
  EXPECT_LT(rms_scaled, 0.05);
  EXPECT_TRUE(aligned_plain < aligned_scaled || rms_plain > 2 * rms_scaled)
      << aligned_plain << " aligned, rms " << rms_plain;
}

TEST(SubpixelRefineTest, RejectsFlatPatchesOtherContentAndTheImageBorder) {
  cv::Mat reference, target;
  MakeShiftedPair(0.5, 0.5, &reference, &target);
  const SubpixelOptions options;
  const cv::Mat flat(160, 200, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE(AlignPatch(flat, {80, 80}, target, {80, 80}, options).ok);
  // Unrelated texture: no offset correlates well.
  cv::Mat other(160, 200, CV_8UC1);
  cv::RNG rng(99);
  rng.fill(other, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(other, other, cv::Size(0, 0), 1.5);
  EXPECT_FALSE(AlignPatch(reference, {80, 80}, other, {80, 80}, options).ok);
  EXPECT_FALSE(AlignPatch(reference, {2, 80}, target, {2, 80}, options).ok);
  EXPECT_FALSE(AlignPatch(reference, {80, 80}, target, {196, 80}, options).ok);
  SubpixelOptions bad;
  bad.search_px = 0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = SubpixelOptions();
  bad.min_score = 2;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace vloc
