#include "vloc/features/orb_extractor.h"

#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

// Random blobs and lines of `contrast` gray levels around `mean`, fixed seed: corners everywhere.
cv::Mat Texture(int width, int height, double mean, double contrast, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat image(height, width, CV_8UC1, cv::Scalar(mean));
  const int count = width * height / 150;
  for (int i = 0; i < count; ++i) {
    const int y = rng.uniform(0, height);  // y first, as gcc drew them (testing/random.h)
    const cv::Point p(rng.uniform(0, width), y);
    const double value = mean + contrast * rng.uniform(-1.0, 1.0);
    if (rng.uniform(0, 2) == 0) {
      cv::circle(image, p, rng.uniform(2, 9), cv::Scalar(value), cv::FILLED);
    } else {
      const int dy = rng.uniform(-15, 16);
      const cv::Point q = p + cv::Point(rng.uniform(-15, 16), dy);
      cv::line(image, p, q, cv::Scalar(value), rng.uniform(1, 4));
    }
  }
  return image;
}

OrbExtractor MakeExtractor(const OrbExtractorOptions& options = {}) {
  Result<OrbExtractor> extractor = OrbExtractor::Create(options);
  VLOC_CHECK(extractor.ok()) << extractor.status().ToString();
  return std::move(extractor).value();
}

TEST(OrbExtractorOptionsTest, DefaultsValidate) {
  EXPECT_TRUE(OrbExtractorOptions().Validate().ok());
}

TEST(OrbExtractorOptionsTest, RejectsEachBadField) {
  const auto invalid = [](auto mutate) {
    OrbExtractorOptions options;
    mutate(options);
    const Status status = options.Validate();
    return !status.ok() && status.code() == StatusCode::kInvalidArgument &&
           !OrbExtractor::Create(options).ok();
  };
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.num_features = -1; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.scale_factor = 1.0; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.scale_factor = std::nan(""); }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.num_levels = 0; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.min_fast_threshold = 0; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.min_fast_threshold = 25; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.ini_fast_threshold = 255; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.edge_threshold_px = 10; }));
  EXPECT_TRUE(invalid([](OrbExtractorOptions& o) { o.cell_size_px = 2; }));
}

TEST(OrbExtractorTest, RejectsBadImages) {
  const OrbExtractor extractor = MakeExtractor();
  EXPECT_EQ(extractor.Extract(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(extractor.Extract(cv::Mat(100, 100, CV_32FC1, 0.5F)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(extractor.Extract(cv::Mat(100, 100, CV_8UC4, cv::Scalar::all(0))).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(OrbExtractorTest, BlackImageGivesNoKeypoints) {
  const OrbExtractor extractor = MakeExtractor();
  const Result<FeatureSet> features = extractor.Extract(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)));
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  EXPECT_TRUE(features->empty());
  EXPECT_EQ(features->descriptors.rows, 0);
  EXPECT_EQ(features->descriptor_type, DescriptorType::kBinary);
}

TEST(OrbExtractorTest, TinyImagesGiveFewOrNoKeypoints) {
  const OrbExtractor extractor = MakeExtractor();
  for (const int size : {1, 5, 38, 39, 40, 60}) {
    const cv::Mat image = Texture(size, size, 128, 100, 3);
    const Result<FeatureSet> features = extractor.Extract(image);
    ASSERT_TRUE(features.ok()) << size << ": " << features.status().ToString();
    EXPECT_EQ(features->descriptors.rows, static_cast<int>(features->size()));
    for (const Keypoint& kp : features->keypoints) {
      EXPECT_GE(kp.x, 18.0F);
      EXPECT_LE(kp.x, size - 19.0F);
    }
    if (size <= 38) {
      EXPECT_TRUE(features->empty()) << size;
    }
  }
}

TEST(OrbExtractorTest, FindsRequestedCountWithConsistentFields) {
  const OrbExtractor extractor = MakeExtractor();
  const cv::Mat image = Texture(640, 480, 128, 100, 1);
  OrbExtractionStats stats;
  const Result<FeatureSet> features = extractor.Extract(image, &stats);
  ASSERT_TRUE(features.ok());
  EXPECT_GE(features->size(), 950U);
  EXPECT_LE(features->size(), 1000U);
  EXPECT_EQ(features->model, "orb");
  EXPECT_EQ(features->descriptors.type(), CV_8UC1);
  EXPECT_EQ(features->descriptors.cols, 32);
  EXPECT_EQ(features->descriptors.rows, static_cast<int>(features->size()));
  std::vector<int> per_octave(8, 0);
  for (const Keypoint& kp : features->keypoints) {
    ASSERT_GE(kp.octave, 0);
    ASSERT_LT(kp.octave, 8);
    ++per_octave[kp.octave];
    EXPECT_NEAR(kp.scale, std::pow(1.2, kp.octave), 1e-4);
    EXPECT_GE(kp.x, 0.0F);
    EXPECT_LT(kp.x, 640.0F);
    EXPECT_GE(kp.y, 0.0F);
    EXPECT_LT(kp.y, 480.0F);
    EXPECT_GE(kp.angle_deg, 0.0F);
    EXPECT_LT(kp.angle_deg, 360.0F);
    EXPECT_GE(kp.score, 7.0F);
  }
  // Budgets shrink with the level's area: level 0 has the most, every level contributes.
  for (int l = 0; l < 8; ++l) EXPECT_GT(per_octave[l], 0) << l;
  EXPECT_GT(per_octave[0], per_octave[7] * 4);
  ASSERT_EQ(stats.kept_per_level.size(), 8U);
  EXPECT_EQ(stats.kept_per_level[0], per_octave[0]);
}

TEST(OrbExtractorTest, IsDeterministicAndAcceptsColor) {
  const OrbExtractor extractor = MakeExtractor();
  const cv::Mat gray = Texture(320, 240, 128, 80, 2);
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  const Result<FeatureSet> a = extractor.Extract(gray);
  const Result<FeatureSet> b = extractor.Extract(bgr);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  ASSERT_GT(a->size(), 0U);
  for (size_t i = 0; i < a->size(); ++i) {
    EXPECT_EQ(a->keypoints[i].x, b->keypoints[i].x);
    EXPECT_EQ(a->keypoints[i].y, b->keypoints[i].y);
  }
  EXPECT_EQ(cv::norm(a->descriptors, b->descriptors, cv::NORM_HAMMING), 0.0);
}

TEST(OrbExtractorTest, RespectsSmallBudgets) {
  const cv::Mat image = Texture(640, 480, 128, 100, 4);
  for (const int budget : {0, 1, 17, 200}) {
    OrbExtractorOptions options;
    options.num_features = budget;
    const Result<FeatureSet> features = MakeExtractor(options).Extract(image);
    ASSERT_TRUE(features.ok());
    EXPECT_EQ(static_cast<int>(features->size()), budget);
  }
}

// Window sizes that the cell count does not divide, small cells and a dim texture that sends
// many cells to the fallback threshold: every keypoint stays inside the detection border.
TEST(OrbExtractorTest, OddSizesAndSmallCellsStayConsistent) {
  for (const cv::Size size : {cv::Size(203, 157), cv::Size(641, 479)}) {
    const cv::Mat image = Texture(size.width, size.height, 70, 12, 8);
    for (const int cell : {8, 13, 30}) {
      OrbExtractorOptions options;
      options.cell_size_px = cell;
      OrbExtractionStats stats;
      const Result<FeatureSet> features = MakeExtractor(options).Extract(image, &stats);
      ASSERT_TRUE(features.ok());
      EXPECT_GT(features->size(), 0U);
      EXPECT_LE(features->size(), 1000U);
      EXPECT_GT(stats.num_retry_cells, 0);
      EXPECT_LE(stats.num_retry_cells, stats.num_cells);
      for (const Keypoint& kp : features->keypoints) {
        const float margin = 19.0F * kp.scale - 1.0F;
        EXPECT_GE(kp.x, margin - 1.0F);
        EXPECT_LE(kp.x, size.width - margin);
        EXPECT_GE(kp.y, margin - 1.0F);
        EXPECT_LE(kp.y, size.height - margin);
      }
    }
  }
}

// Every keypoint of a white square on black must sit on one of its corners, whatever its octave:
// this checks the mapping of level pixels to level-0 pixels.
TEST(OrbExtractorTest, MapsLevelCoordinatesToLevelZero) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(20));
  const cv::Rect square(200, 120, 240, 240);
  image(square).setTo(230);
  // Blurred, so that FAST's non-maximum suppression has a unique maximum at each corner.
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  const Result<FeatureSet> features = MakeExtractor().Extract(image);
  ASSERT_TRUE(features.ok());
  ASSERT_GE(features->size(), 8U);
  const std::vector<cv::Point2f> corners = {{199.5F, 119.5F}, {439.5F, 119.5F},
                                            {199.5F, 359.5F}, {439.5F, 359.5F}};
  std::vector<bool> seen_octave(8, false);
  for (const Keypoint& kp : features->keypoints) {
    double nearest = 1e9;
    for (const cv::Point2f& c : corners) {
      nearest = std::min(nearest, std::hypot(double(kp.x - c.x), double(kp.y - c.y)));
    }
    // Within the FAST circle (radius 3 level pixels) of its level, plus rounding.
    EXPECT_LT(nearest, 3.5 * kp.scale) << kp.x << "," << kp.y << " octave " << kp.octave;
    seen_octave[kp.octave] = true;
  }
  EXPECT_TRUE(seen_octave[0] && seen_octave[4]);
}

// Intensity centroid: a corner with the bright quadrant towards +x,+y points at 45 degrees
// (angles run from x towards y, image y down); mirrored, at 135 degrees.
TEST(OrbExtractorTest, OrientationPointsToTheBrightQuadrant) {
  for (const bool mirrored : {false, true}) {
    cv::Mat image(200, 200, CV_8UC1, cv::Scalar(30));
    const cv::Rect quadrant = mirrored ? cv::Rect(0, 100, 100, 100) : cv::Rect(100, 100, 100, 100);
    image(quadrant).setTo(220);
    cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
    OrbExtractorOptions options;
    options.num_levels = 1;
    const Result<FeatureSet> features = MakeExtractor(options).Extract(image);
    ASSERT_TRUE(features.ok());
    ASSERT_FALSE(features->empty());
    bool found = false;
    for (const Keypoint& kp : features->keypoints) {
      if (std::hypot(kp.x - 99.5F, kp.y - 99.5F) > 3.0F) continue;
      found = true;
      EXPECT_NEAR(kp.angle_deg, mirrored ? 135.0F : 45.0F, 8.0F);
    }
    EXPECT_TRUE(found);
  }
}

// A low-contrast half (amplitude 10) beside a high-contrast half: a single threshold of 20 puts
// everything in the bright half; the per-cell fallback gives the dim half its share.
TEST(OrbExtractorTest, LowContrastRegionsStillGetKeypoints) {
  cv::Mat image = Texture(640, 480, 128, 100, 5);
  Texture(320, 480, 60, 10, 6).copyTo(image(cv::Rect(320, 0, 320, 480)));
  OrbExtractionStats stats;
  const Result<FeatureSet> features = MakeExtractor().Extract(image, &stats);
  ASSERT_TRUE(features.ok());
  int dim = 0;
  for (const Keypoint& kp : features->keypoints) dim += kp.x > 330.0F ? 1 : 0;
  EXPECT_GT(dim, static_cast<int>(features->size()) / 6);
  EXPECT_GT(stats.num_retry_cells, 0);

  OrbExtractorOptions single_threshold;
  single_threshold.min_fast_threshold = single_threshold.ini_fast_threshold;
  const Result<FeatureSet> plain = MakeExtractor(single_threshold).Extract(image);
  ASSERT_TRUE(plain.ok());
  int plain_dim = 0;
  for (const Keypoint& kp : plain->keypoints) plain_dim += kp.x > 330.0F ? 1 : 0;
  EXPECT_LT(plain_dim, dim / 4);
}

// Share of the textured 40 px cells of `image` (inside the detection border; intensity standard
// deviation >= 4) that hold at least one of `points`. Returns the number of textured cells too.
double TexturedCellCoverage(const cv::Mat& image, const std::vector<cv::Point2f>& points,
                            int* num_textured) {
  constexpr int kCell = 40;
  int textured = 0;
  int covered = 0;
  for (int y = 20; y + kCell <= image.rows - 20; y += kCell) {
    for (int x = 20; x + kCell <= image.cols - 20; x += kCell) {
      cv::Scalar mean, stddev;
      cv::meanStdDev(image(cv::Rect(x, y, kCell, kCell)), mean, stddev);
      if (stddev[0] < 4.0) continue;
      ++textured;
      for (const cv::Point2f& p : points) {
        if (p.x >= x && p.x < x + kCell && p.y >= y && p.y < y + kCell) {
          ++covered;
          break;
        }
      }
    }
  }
  *num_textured = textured;
  return textured > 0 ? double(covered) / textured : 0.0;
}

std::vector<cv::Point2f> Positions(const FeatureSet& features) {
  std::vector<cv::Point2f> points;
  for (const Keypoint& kp : features.keypoints) points.emplace_back(kp.x, kp.y);
  return points;
}

// The night picture of the day/night pair (street lights, dark trees and road): close to the
// requested count and spread over the textured parts. OpenCV's ORB finds as many keypoints but
// piles them onto the lit area; a single FAST threshold of 20 leaves the dark cells empty.
TEST(OrbExtractorTest, NightImageGetsRequestedCountSpreadOverTexture) {
  VLOC_DATA_OR_SKIP(path, "day_night_pair/1.jpg");
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty()) << path;
  const OrbExtractorOptions options;
  const Result<FeatureSet> features = MakeExtractor(options).Extract(image);
  ASSERT_TRUE(features.ok());
  OrbExtractorOptions single_threshold = options;
  single_threshold.min_fast_threshold = single_threshold.ini_fast_threshold;
  const Result<FeatureSet> fixed = MakeExtractor(single_threshold).Extract(image);
  ASSERT_TRUE(fixed.ok());
  std::vector<cv::KeyPoint> plain;
  cv::ORB::create(options.num_features)->detect(image, plain);
  std::vector<cv::Point2f> plain_points;
  cv::KeyPoint::convert(plain, plain_points);

  int textured = 0;
  const double coverage = TexturedCellCoverage(image, Positions(*features), &textured);
  const double fixed_coverage = TexturedCellCoverage(image, Positions(*fixed), &textured);
  const double plain_coverage = TexturedCellCoverage(image, plain_points, &textured);
  std::printf("night image %dx%d, %d requested, %d textured cells: vloc ORB %zu keypoints "
              "(cells %.0f%%), FAST 20 only %zu (%.0f%%), cv::ORB %zu (%.0f%%)\n",
              image.cols, image.rows, options.num_features, textured, features->size(),
              100 * coverage, fixed->size(), 100 * fixed_coverage, plain.size(),
              100 * plain_coverage);
  ASSERT_GT(textured, 10);
  EXPECT_GE(features->size(), static_cast<size_t>(0.95 * options.num_features));
  EXPECT_GE(coverage, 0.6);
  EXPECT_GT(coverage, plain_coverage + 0.2);
  EXPECT_GT(coverage, fixed_coverage);
}

}  // namespace
}  // namespace vloc
