#include "vloc/features/keypoint_selection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace vloc {
namespace {

cv::Mat RandomScoreMap(cv::Size size, unsigned seed) {
  cv::Mat score(size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(score, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(score, score, cv::Size(5, 5), 1.0);
  return score;
}

bool IsLocalMax(const cv::Mat& s, int x, int y, cv::Size valid) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int nx = x + dx;
      const int ny = y + dy;
      if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= valid.width || ny >= valid.height) {
        continue;
      }
      if (s.at<float>(ny, nx) > s.at<float>(y, x)) return false;
    }
  }
  return true;
}

// Greedy reference: every local maximum, strongest first, O(n^2) spacing test.
std::vector<ScoredPixel> ReferenceSelect(const cv::Mat& s, cv::Size valid,
                                         const KeypointSelectionOptions& o) {
  std::vector<ScoredPixel> candidates;
  for (int y = o.border_px; y < valid.height - o.border_px; ++y) {
    for (int x = o.border_px; x < valid.width - o.border_px; ++x) {
      if (s.at<float>(y, x) > o.min_score && IsLocalMax(s, x, y, valid)) {
        candidates.push_back({x, y, s.at<float>(y, x)});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const ScoredPixel& a, const ScoredPixel& b) { return a.score > b.score; });
  std::vector<ScoredPixel> out;
  for (const ScoredPixel& c : candidates) {
    if (static_cast<int>(out.size()) >= o.max_keypoints) break;
    bool ok = true;
    for (const ScoredPixel& p : out) {
      const float dx = static_cast<float>(p.x - c.x);
      const float dy = static_cast<float>(p.y - c.y);
      if (dx * dx + dy * dy < o.min_distance_px * o.min_distance_px) ok = false;
    }
    if (ok) out.push_back(c);
  }
  return out;
}

TEST(KeypointSelectionTest, MatchesGreedyReferenceAndKeepsSpacing) {
  for (const float min_distance : {0.0F, 3.0F, 7.5F, 16.0F}) {
    const cv::Mat score = RandomScoreMap({160, 120}, 11);
    KeypointSelectionOptions options;
    options.max_keypoints = 150;
    options.min_distance_px = min_distance;
    options.border_px = 3;
    ASSERT_TRUE(options.Validate().ok());
    KeypointSelector selector;
    const std::vector<ScoredPixel> got = selector.Select(score, score.size(), cv::Mat(), options);
    const std::vector<ScoredPixel> want = ReferenceSelect(score, score.size(), options);
    ASSERT_EQ(got.size(), want.size()) << "min distance " << min_distance;
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].x, want[i].x);
      EXPECT_EQ(got[i].y, want[i].y);
    }
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_GE(got[i].x, 3);
      EXPECT_LT(got[i].x, 160 - 3);
      if (i > 0) {
        EXPECT_GE(got[i - 1].score, got[i].score);
      }
      for (size_t j = 0; j < i; ++j) {
        EXPECT_GE(std::hypot(got[i].x - got[j].x, got[i].y - got[j].y), min_distance);
      }
    }
  }
}

TEST(KeypointSelectionTest, StopsAtMaxKeypointsAndHonoursThresholdAndMask) {
  const cv::Mat score = RandomScoreMap({128, 96}, 3);
  KeypointSelectionOptions options;
  options.max_keypoints = 10;
  KeypointSelector selector;
  EXPECT_EQ(selector.Select(score, score.size(), cv::Mat(), options).size(), 10U);

  options.max_keypoints = 10000;
  options.min_score = 2.0F;  // above every score
  EXPECT_TRUE(selector.Select(score, score.size(), cv::Mat(), options).empty());

  options.min_score = 0.0F;
  cv::Mat mask(score.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(40, 30, 30, 20)).setTo(255);
  const auto& picked = selector.Select(score, score.size(), mask, options);
  ASSERT_FALSE(picked.empty());
  for (const ScoredPixel& p : picked) {
    EXPECT_TRUE(cv::Rect(40, 30, 30, 20).contains(cv::Point(p.x, p.y)));
  }
}

TEST(KeypointSelectionTest, PlateauGivesOneKeypointAndPaddingIsIgnored) {
  cv::Mat score(64, 64, CV_32F, cv::Scalar(0.0F));
  score(cv::Rect(20, 20, 3, 3)).setTo(0.5F);  // a flat 3x3 plateau
  score.at<float>(10, 50) = 0.9F;             // in the padding beyond valid width 40
  KeypointSelectionOptions options;
  options.min_distance_px = 0.0F;
  KeypointSelector selector;
  const auto& picked = selector.Select(score, cv::Size(40, 64), cv::Mat(), options);
  ASSERT_EQ(picked.size(), 1U);
  EXPECT_EQ(picked[0].score, 0.5F);
}

TEST(KeypointSelectionTest, ValidateRejectsBadOptions) {
  KeypointSelectionOptions options;
  options.max_keypoints = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.min_distance_px = -1.0F;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.border_px = -2;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace vloc
