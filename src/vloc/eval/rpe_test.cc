#include "vloc/eval/rpe.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vloc {
namespace {

Trajectory Line(int n, double step_m) {
  Trajectory trajectory;
  for (int i = 0; i < n; ++i) {
    StampedPose pose;
    pose.timestamp_s = 0.5 * i;
    pose.world_from_cam = Rigid3d(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ())),
        Eigen::Vector3d(step_m * i, 0.01 * i * i, 0.0));
    trajectory.push_back(pose);
  }
  return trajectory;
}

using PairList = IdPairs;

TEST(RpePairs, ByIndexConsecutiveAndAllPairs) {
  EXPECT_EQ(PairsByIndex(7, 2, false), (PairList{{0, 2}, {2, 4}, {4, 6}}));
  EXPECT_EQ(PairsByIndex(6, 2, false), (PairList{{0, 2}, {2, 4}}));
  EXPECT_EQ(PairsByIndex(6, 2, true), (PairList{{0, 2}, {1, 3}, {2, 4}, {3, 5}}));
  EXPECT_EQ(PairsByIndex(3, 1, false), (PairList{{0, 1}, {1, 2}}));
  EXPECT_TRUE(PairsByIndex(2, 2, false).empty());
}

TEST(RpePairs, ByPathKeepsIndicesWhereThePathReachesDelta) {
  Trajectory path;
  for (int i = 0; i < 7; ++i) {
    StampedPose pose;
    pose.world_from_cam.translation = Eigen::Vector3d(0.5 * i, 0, 0);  // 0.5 m steps, exact
    path.push_back(pose);
  }
  // Path reaches 1 m at index 2, then again 1 m later at 4 and 6 (evo keeps indices, not 0).
  EXPECT_EQ(PairsByPath(path, 1.0, 0.1, false), (PairList{{2, 4}, {4, 6}}));
  // delta 0 keeps every index.
  EXPECT_EQ(PairsByPath(path, 0.0, 0.0, false).size(), 6u);
  // All pairs: from each i the j whose distance is closest to 1 m, within the tolerance.
  EXPECT_EQ(PairsByPath(path, 1.0, 0.1, true), (PairList{{0, 2}, {1, 3}, {2, 4}, {3, 5}, {4, 6}}));
  // 0.75 m is 0.25 m from both 0.5 and 1.0: the nearer index wins; tolerance 0.1 rejects all.
  EXPECT_TRUE(PairsByPath(path, 0.75, 0.1, true).empty());
  EXPECT_EQ(PairsByPath(path, 0.75, 0.25, true)[0], (std::pair<size_t, size_t>{0, 1}));
}

TEST(Rpe, InvariantToAGlobalMotionOfTheEstimate) {
  const Trajectory gt = Line(40, 0.3);
  Trajectory est = gt;
  const Rigid3d other_from_world(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 1, 0).normalized())),
      Eigen::Vector3d(5, -3, 2));
  for (StampedPose& pose : est) pose.world_from_cam = other_from_world * pose.world_from_cam;
  const Result<RpeResult> rpe = ComputeRpe(gt, est);
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  EXPECT_EQ(rpe->errors.size(), 39u);
  EXPECT_LT(rpe->errors.translation_stats.max, 1e-12);
  EXPECT_LT(rpe->errors.rotation_stats.max, 1e-6);
}

TEST(Rpe, OneBadStepShowsInOnePair) {
  const Trajectory gt = Line(10, 0.3);
  Trajectory est = gt;
  // From pose 5 on, the estimate is displaced by 0.2 m along the camera x axis of pose 4 and
  // turned by 3 degrees: only the pair (4, 5) sees it.
  const Rigid3d step_error(Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * M_PI / 180.0,
                                                                 Eigen::Vector3d::UnitX())),
                           Eigen::Vector3d(0.2, 0, 0));
  const Rigid3d correction = est[4].world_from_cam * step_error * est[4].world_from_cam.Inverse();
  for (size_t i = 5; i < est.size(); ++i) est[i].world_from_cam = correction * est[i].world_from_cam;
  RpeOptions options;
  const Result<RpeResult> rpe = ComputeRpe(gt, est, options);
  ASSERT_TRUE(rpe.ok());
  ASSERT_EQ(rpe->errors.size(), 9u);
  for (size_t k = 0; k < 9; ++k) {
    const bool bad = rpe->id_pairs[k] == std::pair<size_t, size_t>{4, 5};
    EXPECT_NEAR(rpe->errors.rotation_deg[k], bad ? 3.0 : 0.0, 1e-6) << k;
    if (!bad) {
      EXPECT_LT(rpe->errors.translation_m[k], 1e-12) << k;
    }
  }
  EXPECT_GT(rpe->errors.translation_stats.max, 0.01);
  EXPECT_EQ(rpe->errors.timestamps_s[4], est[5].timestamp_s);
}

TEST(Rpe, DeltaWithoutPairsIsAnError) {
  const Trajectory gt = Line(5, 0.3);
  RpeOptions options;
  options.delta = 5;
  const Result<RpeResult> rpe = ComputeRpe(gt, gt, options);
  ASSERT_FALSE(rpe.ok());
  EXPECT_EQ(rpe.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(rpe.status().message().find("no pose pair"), std::string::npos);
  options.delta = 100.0;
  options.delta_unit = DeltaUnit::kMeters;
  EXPECT_FALSE(ComputeRpe(gt, gt, options).ok());
}

TEST(Rpe, RejectsBadDeltas) {
  const Trajectory gt = Line(5, 0.3);
  RpeOptions options;
  options.delta = 1.5;
  EXPECT_EQ(ComputeRpe(gt, gt, options).status().code(), StatusCode::kInvalidArgument);
  options.delta = 0;
  EXPECT_EQ(ComputeRpe(gt, gt, options).status().code(), StatusCode::kInvalidArgument);
  options.delta = -1;
  options.delta_unit = DeltaUnit::kMeters;
  EXPECT_EQ(ComputeRpe(gt, gt, options).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace vloc
