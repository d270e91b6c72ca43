#include "vloc/map/map_index.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "vloc/map/synthetic_map.h"

namespace vloc {
namespace {

TEST(MapIndex, KeyframesNearAreSortedByDistance) {
  const PriorMap map = MakeSyntheticMap({});
  const MapIndex index(map);
  const MapKeyframe& first = map.keyframes()[0];
  const auto near = index.KeyframesNear(first.center_in_map(), 4.0, 10);
  // 20 keyframes on a circle of radius 10 m are 3.13 m apart: itself and both neighbours.
  ASSERT_EQ(near.size(), 3u);
  EXPECT_EQ(near[0], first.id);
  std::set<uint32_t> neighbours = {near[1].value, near[2].value};
  EXPECT_EQ(neighbours,
            (std::set<uint32_t>{map.keyframes()[1].id.value, map.keyframes()[19].id.value}));
  EXPECT_EQ(index.KeyframesNear(first.center_in_map(), 4.0, 1).size(), 1u);
  EXPECT_TRUE(index.KeyframesNear(Eigen::Vector3d(100, 100, 100), 4.0, 10).empty());
}

TEST(MapIndex, CovisibilityCountsSharedPoints) {
  const PriorMap map = MakeSyntheticMap({});
  const MapIndex index(map);
  const MapKeyframe& keyframe = map.keyframes()[5];
  // Count by brute force.
  std::map<uint32_t, int> expected;
  for (const MapPoint& point : map.points()) {
    bool seen = false;
    for (const MapObservation& o : point.observations) seen |= o.keyframe == keyframe.id;
    if (!seen) continue;
    for (const MapObservation& o : point.observations) {
      if (o.keyframe != keyframe.id) ++expected[o.keyframe.value];
    }
  }
  const auto covisible = index.CovisibleKeyframes(keyframe.id, 10);
  ASSERT_EQ(covisible.size(), expected.size());
  for (const auto& [id, count] : covisible) EXPECT_EQ(count, expected[id.value]);
  EXPECT_TRUE(index.CovisibleKeyframes(MapKeyframeId(7777), 10).empty());
}

TEST(MapIndex, VisiblePointsAreInFrontInsideAndFromTheMappedSide) {
  const PriorMap map = MakeSyntheticMap({});
  const MapIndex index(map);
  const MapKeyframe& keyframe = map.keyframes()[3];
  const Camera& camera = map.metadata().cameras[0];
  const auto visible = index.PointsVisibleFrom(keyframe.cam_from_map, camera);
  ASSERT_FALSE(visible.empty());
  std::set<int> visible_set(visible.begin(), visible.end());
  // Every point this keyframe observes is visible from its own pose.
  for (MapPointId id : keyframe.point_ids) {
    if (!id.valid()) continue;
    EXPECT_TRUE(visible_set.count(map.PointIndex(id))) << id.value;
  }
  for (int i : visible) {
    Eigen::Vector2d pixel;
    EXPECT_EQ(
        camera.Project(keyframe.cam_from_map * map.points()[static_cast<size_t>(i)].position_in_map,
                       &pixel),
        ProjectionStatus::kSuccessful);
  }
  // Turned around (looking at the circle's centre), the camera sees none of the ring's points.
  const Rigid3d turned =
      Rigid3d(ExpSO3(Eigen::Vector3d(0, M_PI, 0)), Eigen::Vector3d::Zero()) * keyframe.cam_from_map;
  EXPECT_TRUE(index.PointsVisibleFrom(turned, camera).empty());
}

TEST(MapIndex, RetrievalFindsTheKeyframeOfItsOwnDescriptor) {
  const PriorMap map = MakeSyntheticMap({});
  const MapIndex index(map);
  for (const MapKeyframe& keyframe : map.keyframes()) {
    const auto top = index.Retrieve(keyframe.global_descriptor, 3);
    ASSERT_EQ(top.size(), 3u);
    EXPECT_EQ(top[0].id, keyframe.id);
    EXPECT_NEAR(top[0].similarity, 1.0F, 1e-5);
    EXPECT_GE(top[0].similarity, top[1].similarity);
  }
  EXPECT_TRUE(index.Retrieve({1.0F, 2.0F}, 3).empty());  // wrong length
}

}  // namespace
}  // namespace vloc
