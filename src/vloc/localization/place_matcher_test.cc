#include "vloc/localization/place_matcher.h"

#include <gtest/gtest.h>

#include <random>

#include "vloc/map/synthetic_map.h"

namespace vloc {
namespace {

// Query rows: noisy copies of some map points' descriptors, plus random rows.
cv::Mat NoisyCopies(const PriorMap& map, const std::vector<int>& points, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  cv::Mat rows;
  for (int p : points) {
    cv::Mat row = map.descriptors().row(p).clone();
    for (int d = 0; d < row.cols; ++d) row.at<float>(d) += 0.05F * normal(rng);
    rows.push_back(cv::Mat(row / cv::norm(row)));
  }
  for (int i = 0; i < 50; ++i) {
    cv::Mat row(1, map.descriptors().cols, CV_32F);
    for (int d = 0; d < row.cols; ++d) row.at<float>(d) = normal(rng);
    rows.push_back(cv::Mat(row / cv::norm(row)));
  }
  return rows;
}

TEST(PlaceMatcher, AgreesWithBruteForceMatchingOnEachPlace) {
  const PriorMap map = MakeSyntheticMap({});
  const std::vector<int> place_a = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  const std::vector<int> place_b = {10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22};
  const cv::Mat query = NoisyCopies(map, {3, 12, 14, 20, 21}, 1);
  std::vector<int> all = place_a;
  all.insert(all.end(), place_b.begin(), place_b.end());
  const PlaceMatcher matcher(map, query, all, 0.9F, 1.0F);
  for (const std::vector<int>& place : {place_a, place_b}) {
    cv::Mat train;
    for (int p : place) train.push_back(map.descriptors().row(p));
    DescriptorMatchOptions options;
    options.ratio = 0.9F;
    options.mutual = true;
    options.max_distance = 1.0F;
    const std::vector<Match> expected = MatchDescriptors(query, train, DescriptorType::kFloat, options).value();
    const std::vector<Match> got = matcher.MatchPlace(place);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].query, expected[i].query);
      EXPECT_EQ(got[i].train, place[static_cast<size_t>(expected[i].train)]);
      EXPECT_NEAR(got[i].distance, expected[i].distance, 1e-4);
    }
  }
  // The noisy copies find their points: 3, 12 and 14 in place a, 12, 14, 20 and 21 in b.
  EXPECT_EQ(matcher.MatchPlace(place_a).size(), 3u);
  EXPECT_EQ(matcher.MatchPlace(place_b).size(), 4u);
}

}  // namespace
}  // namespace vloc
