// End to end on a real pair: vloc's ORB extractor and the Hamming matcher on HPatches
// v_churchill, scored against the ground-truth homography. This checks what the unit tests
// cannot: that level-0 coordinates and rBRIEF descriptors of all octaves agree across images.

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "vloc/features/orb_extractor.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

// Reads a 3x3 homography (whitespace-separated, row-major); empty on failure.
cv::Matx33d ReadHomography(const std::string& path, bool* ok) {
  std::ifstream in(path);
  cv::Matx33d h;
  for (int i = 0; i < 9; ++i) {
    if (!(in >> h.val[i])) {
      *ok = false;
      return h;
    }
  }
  *ok = true;
  return h;
}

TEST(OrbMatchingTest, HpatchesPairMatchesAgreeWithHomography) {
  VLOC_DATA_OR_SKIP(dir, "hpatches_v_churchill");
  bool ok = false;
  const cv::Matx33d h = ReadHomography(dir + "/H_1_2", &ok);
  ASSERT_TRUE(ok) << dir << "/H_1_2";
  const cv::Mat image1 = cv::imread(dir + "/1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat image2 = cv::imread(dir + "/2.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image1.empty() || image2.empty());

  const OrbExtractor extractor = OrbExtractor::Create(OrbExtractorOptions()).value();
  const Result<FeatureSet> f1 = extractor.Extract(image1);
  const Result<FeatureSet> f2 = extractor.Extract(image2);
  ASSERT_TRUE(f1.ok() && f2.ok());
  const Result<std::vector<Match>> matches = MatchFeatures(*f1, *f2, DescriptorMatchOptions());
  ASSERT_TRUE(matches.ok());

  int correct = 0;
  for (const Match& m : *matches) {
    const Keypoint& a = f1->keypoints[m.query];
    const Keypoint& b = f2->keypoints[m.train];
    const cv::Vec3d p = h * cv::Vec3d(a.x, a.y, 1.0);
    const double error = std::hypot(p[0] / p[2] - b.x, p[1] / p[2] - b.y);
    // 3 px, grown with the octave of the coarser keypoint.
    if (error < 3.0 * std::max(a.scale, b.scale)) ++correct;
  }
  const double precision = matches->empty() ? 0.0 : double(correct) / matches->size();
  std::printf("v_churchill 1-2: %zu / %zu keypoints, %zu matches, %d correct (%.0f%%)\n",
              f1->size(), f2->size(), matches->size(), correct, 100 * precision);
  EXPECT_GE(correct, 50);
  EXPECT_GE(precision, 0.6);
}

}  // namespace
}  // namespace vloc
