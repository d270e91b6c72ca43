#include "vloc/map/prior_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unordered_set>

#include "vloc/map/synthetic_map.h"

namespace vloc {
namespace {

TEST(WithoutKeyframes, RemovesTheStretchAndEveryPointItObserves) {
  const PriorMap map = MakeSyntheticMap({});
  ASSERT_EQ(map.keyframes().size(), 20u);
  const Result<PriorMap> holed = WithoutKeyframes(map, 5, 9);
  ASSERT_TRUE(holed.ok()) << holed.status().ToString();
  ASSERT_TRUE(holed->Validate().ok()) << holed->Validate().ToString();
  ASSERT_EQ(holed->keyframes().size(), 15u);
  std::unordered_set<MapKeyframeId> removed;
  for (size_t i = 5; i <= 9; ++i) removed.insert(map.keyframes()[i].id);
  for (const MapKeyframe& keyframe : holed->keyframes()) EXPECT_EQ(removed.count(keyframe.id), 0u);

  // Exactly the points without an observation in the hole are kept, with their descriptors and
  // all their observations.
  size_t expected = 0;
  for (size_t i = 0; i < map.points().size(); ++i) {
    const MapPoint& point = map.points()[i];
    bool in_hole = false;
    for (const MapObservation& o : point.observations) in_hole |= removed.count(o.keyframe) != 0;
    const MapPoint* kept = holed->FindPoint(point.id);
    ASSERT_EQ(kept == nullptr, in_hole) << "point " << point.id.value;
    if (in_hole) continue;
    ++expected;
    EXPECT_EQ(kept->observations.size(), point.observations.size());
    const cv::Mat row = holed->descriptors().row(holed->PointIndex(point.id));
    EXPECT_EQ(cv::norm(row, map.descriptors().row(static_cast<int>(i)), cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(holed->points().size(), expected);
  EXPECT_LT(expected, map.points().size());
  EXPECT_GT(expected, 0u);

  EXPECT_THAT(WithoutKeyframes(map, 18, 20).status().message(),
              ::testing::HasSubstr("outside the map's 20"));
  EXPECT_FALSE(WithoutKeyframes(map, 3, 2).ok());
}

}  // namespace
}  // namespace vloc
