#include "vloc/tracking/local_map.h"

#include <gtest/gtest.h>

namespace vloc::tracking {
namespace {

MapKeyframe MakeKeyframe(int64_t id, int keypoints, double x) {
  MapKeyframe kf;
  kf.id = KeyframeId(id);
  kf.cam_from_odom = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-x, 0, 0));
  kf.features.descriptor_type = DescriptorType::kBinary;
  kf.features.keypoints.resize(keypoints);
  kf.features.descriptors = cv::Mat(keypoints, 32, CV_8U, cv::Scalar(0));
  for (int i = 0; i < keypoints; ++i) {
    kf.features.descriptors.at<uchar>(i, 0) = static_cast<uchar>(i);
    kf.features.keypoints[i].octave = 0;
  }
  kf.right_u.assign(keypoints, -1.0F);
  kf.depth_m.assign(keypoints, 0.0F);
  return kf;
}

TEST(LocalMapTest, ObservationsStayConsistentOnBothSides) {
  LocalMap map;
  map.AddKeyframe(MakeKeyframe(0, 5, 0.0));
  map.AddKeyframe(MakeKeyframe(1, 5, 0.1));
  map.AddKeyframe(MakeKeyframe(2, 5, 0.2));
  const PointId a = map.AddPoint(Eigen::Vector3d(0, 0, 2), KeyframeId(0), 0);
  const PointId b = map.AddPoint(Eigen::Vector3d(1, 0, 2), KeyframeId(0), 1);
  EXPECT_NE(a, b);
  EXPECT_TRUE(map.AddObservation(a, KeyframeId(1), 3));
  EXPECT_FALSE(map.AddObservation(a, KeyframeId(1), 4)) << "second observation by one keyframe";
  EXPECT_FALSE(map.AddObservation(b, KeyframeId(1), 3)) << "keypoint already has a point";
  EXPECT_TRUE(map.AddObservation(b, KeyframeId(1), 4));
  EXPECT_TRUE(map.AddObservation(a, KeyframeId(2), 0));
  EXPECT_EQ(map.keyframe(KeyframeId(1))->point_ids[3], a);
  EXPECT_EQ(map.point(a)->KeypointIn(KeyframeId(1)), 3);

  const auto covisible = map.Covisible(KeyframeId(1), 1, 10);
  ASSERT_EQ(covisible.size(), 2U);
  EXPECT_EQ(covisible[0].first, KeyframeId(0));  // shares two points
  EXPECT_EQ(covisible[0].second, 2);
  EXPECT_EQ(covisible[1].second, 1);
  EXPECT_EQ(map.Covisible(KeyframeId(1), 2, 10).size(), 1U);

  map.RemoveKeyframe(KeyframeId(0));
  EXPECT_EQ(map.keyframe(KeyframeId(0)), nullptr);
  EXPECT_EQ(map.point(a)->NumObservations(), 2);
  EXPECT_EQ(map.point(b)->NumObservations(), 1);
  map.RemoveObservation(b, KeyframeId(1));
  EXPECT_EQ(map.point(b), nullptr) << "a point without observations is removed";
  EXPECT_FALSE(map.keyframe(KeyframeId(1))->point_ids[4].valid());
  map.RemovePoint(a);
  EXPECT_FALSE(map.keyframe(KeyframeId(2))->point_ids[0].valid());
  EXPECT_TRUE(map.points().empty());
}

TEST(LocalMapTest, StatsAndSnapshot) {
  LocalMap map;
  map.AddKeyframe(MakeKeyframe(0, 3, 0.0));
  map.AddKeyframe(MakeKeyframe(1, 3, 1.0));
  const PointId a = map.AddPoint(Eigen::Vector3d(0.5, 0, 2), KeyframeId(0), 2);
  ASSERT_TRUE(map.AddObservation(a, KeyframeId(1), 1));
  const std::vector<float> scales = {1.0F, 1.2F, 1.44F};
  map.UpdatePointStats(a, scales);
  const MapPoint* p = map.point(a);
  EXPECT_NEAR(p->normal.norm(), 1.0, 1e-9);
  EXPECT_NEAR(p->normal.x(), 0.0, 1e-9) << "views from x = 0 and x = 1 average to straight";
  const double distance = std::sqrt(0.25 + 4.0);
  EXPECT_NEAR(p->max_distance_m, distance, 1e-5);
  EXPECT_NEAR(p->min_distance_m, distance / 1.44, 1e-5);

  const auto snapshot = MakeSnapshot(map, 3, KeyframeId(1));
  EXPECT_EQ(snapshot->map_epoch, 3U);
  ASSERT_EQ(snapshot->points.size(), 1U);
  EXPECT_EQ(snapshot->IndexOf(a), 0);
  EXPECT_EQ(snapshot->IndexOf(PointId(99)), -1);
  EXPECT_EQ(snapshot->descriptors.rows, 1);
  EXPECT_EQ(snapshot->keyframe_poses.size(), 2U);
  EXPECT_EQ(snapshot->newest_keyframe_points, 1);
  map.Clear();
  EXPECT_EQ(snapshot->points.size(), 1U) << "snapshots are copies";
}

TEST(LocalMapTest, MergeMovesObservationsAndKeepsIdsConsistent) {
  LocalMap map;
  for (int k = 0; k < 3; ++k) map.AddKeyframe(MakeKeyframe(k, 3, static_cast<double>(k)));
  // a: keyframes 0 and 1; b: keyframes 1 (another keypoint) and 2.
  const PointId a = map.AddPoint(Eigen::Vector3d(0, 0, 2), KeyframeId(0), 0);
  ASSERT_TRUE(map.AddObservation(a, KeyframeId(1), 0));
  const PointId b = map.AddPoint(Eigen::Vector3d(0.01, 0, 2), KeyframeId(1), 2);
  ASSERT_TRUE(map.AddObservation(b, KeyframeId(2), 1));
  map.MergePoint(b, a);
  EXPECT_EQ(map.point(b), nullptr);
  ASSERT_NE(map.point(a), nullptr);
  EXPECT_EQ(map.point(a)->NumObservations(), 3) << "keyframe 2 moves over, keyframe 1 has a";
  EXPECT_EQ(map.point(a)->KeypointIn(KeyframeId(2)), 1);
  EXPECT_EQ(map.keyframe(KeyframeId(2))->point_ids[1], a);
  EXPECT_FALSE(map.keyframe(KeyframeId(1))->point_ids[2].valid())
      << "the dropped point's keypoint in a keyframe that already sees a is freed";
  EXPECT_EQ(map.keyframe(KeyframeId(1))->point_ids[0], a);
  map.MergePoint(a, a);  // same point: nothing happens
  EXPECT_EQ(map.point(a)->NumObservations(), 3);
  const PointId c(77);
  map.AddPointWithId(c, Eigen::Vector3d(1, 0, 2), KeyframeId(0), 1);
  EXPECT_EQ(map.keyframe(KeyframeId(0))->point_ids[1], c);
  EXPECT_GT(map.AddPoint(Eigen::Vector3d(1, 1, 2), KeyframeId(0), 2).value, c.value)
      << "automatic ids continue after explicit ones";
}

}  // namespace
}  // namespace vloc::tracking
