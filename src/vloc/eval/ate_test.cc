#include "vloc/eval/ate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vloc {
namespace {

// A wavy 3D path with changing orientation, 30 Hz.
Trajectory MakeGroundTruth(int n) {
  Trajectory trajectory;
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    StampedPose pose;
    pose.timestamp_s = 1000.0 + t;
    pose.world_from_cam = Rigid3d(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * t, Eigen::Vector3d(0.2, 0.3, 1.0).normalized())),
        Eigen::Vector3d(std::cos(t), std::sin(1.3 * t), 0.2 * t));
    trajectory.push_back(pose);
  }
  return trajectory;
}

Trajectory Transform(const Sim3d& new_from_old, const Trajectory& trajectory) {
  Trajectory moved = trajectory;
  for (StampedPose& pose : moved) pose.world_from_cam = TransformPose(new_from_old, pose.world_from_cam);
  return moved;
}

const Sim3d kEstFromGt(1.7,
                       Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, -2, 0.5).normalized())),
                       Eigen::Vector3d(3.0, -1.0, 2.0));

TEST(Ate, Sim3AlignmentUndoesASimilarity) {
  const Trajectory gt = MakeGroundTruth(100);
  const Trajectory est = Transform(kEstFromGt, gt);
  AteOptions options;
  options.alignment = AlignmentType::kSim3;
  const Result<AteResult> ate = ComputeAte(gt, est, options);
  ASSERT_TRUE(ate.ok()) << ate.status().ToString();
  EXPECT_EQ(ate->errors.translation_stats.count, 100u);
  EXPECT_LT(ate->errors.translation_stats.max, 1e-9);
  EXPECT_LT(ate->errors.rotation_stats.max, 1e-6);
  EXPECT_NEAR(ate->gt_from_est.scale, 1.0 / 1.7, 1e-12);

  // SE(3) cannot undo the scale, so the error stays large.
  options.alignment = AlignmentType::kSe3;
  const Result<AteResult> se3 = ComputeAte(gt, est, options);
  ASSERT_TRUE(se3.ok());
  EXPECT_GT(se3->errors.translation_stats.rmse, 0.05);
  EXPECT_LT(se3->errors.rotation_stats.max, 1e-6);  // rotations still align exactly
}

TEST(Ate, NoAlignmentMeasuresAConstantOffset) {
  const Trajectory gt = MakeGroundTruth(50);
  const Trajectory est =
      Transform(Sim3d(1.0, Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0.0, -0.4)), gt);
  AteOptions options;
  options.alignment = AlignmentType::kNone;
  const Result<AteResult> ate = ComputeAte(gt, est, options);
  ASSERT_TRUE(ate.ok());
  EXPECT_NEAR(ate->errors.translation_stats.rmse, 0.5, 1e-12);
  EXPECT_NEAR(ate->errors.translation_stats.std, 0.0, 1e-9);
  EXPECT_LT(ate->errors.rotation_stats.max, 1e-6);
}

TEST(Ate, RotationErrorIsTheAngleInDegrees) {
  const Trajectory gt = MakeGroundTruth(20);
  Trajectory est = gt;
  for (size_t i = 0; i < est.size(); ++i) {
    // A rotation about the camera's own axis, of i degrees: the error angle is i degrees.
    const double angle_rad = static_cast<double>(i) * M_PI / 180.0;
    est[i].world_from_cam.rotation =
        est[i].world_from_cam.rotation * Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitY());
  }
  AteOptions options;
  options.alignment = AlignmentType::kNone;
  const Result<AteResult> ate = ComputeAte(gt, est, options);
  ASSERT_TRUE(ate.ok());
  for (size_t i = 0; i < est.size(); ++i) {
    EXPECT_NEAR(ate->errors.rotation_deg[i], static_cast<double>(i), 1e-9);
  }
  EXPECT_NEAR(ate->errors.rotation_stats.max, 19.0, 1e-9);
  EXPECT_NEAR(ate->errors.rotation_stats.median, 9.5, 1e-9);
  EXPECT_LT(ate->errors.translation_stats.max, 1e-15);
}

TEST(Ate, TooFewPairsForAlignment) {
  const Trajectory gt = MakeGroundTruth(2);
  const Result<AteResult> ate = ComputeAte(gt, gt);
  ASSERT_FALSE(ate.ok());
  EXPECT_EQ(ate.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(ate.status().message().find("too few associated pairs"), std::string::npos);
  AteOptions options;
  options.alignment = AlignmentType::kNone;
  EXPECT_TRUE(ComputeAte(gt, gt, options).ok());  // no alignment, no minimum
}

TEST(Ate, CollinearPositionsCannotBeAligned) {
  Trajectory gt = MakeGroundTruth(10);
  for (size_t i = 0; i < gt.size(); ++i) gt[i].world_from_cam.translation = Eigen::Vector3d(i, 0, 0);
  const Result<AteResult> ate = ComputeAte(gt, gt);
  ASSERT_FALSE(ate.ok());
  EXPECT_NE(ate.status().message().find("degenerate"), std::string::npos);
}

TEST(Ate, NoAssociatedPairs) {
  Trajectory est = MakeGroundTruth(10);
  for (StampedPose& pose : est) pose.timestamp_s += 100.0;
  const Result<AteResult> ate = ComputeAte(MakeGroundTruth(10), est);
  ASSERT_FALSE(ate.ok());
  EXPECT_EQ(ate.status().code(), StatusCode::kNotFound);
}

TEST(AlignmentType, NamesRoundTrip) {
  for (const AlignmentType type : {AlignmentType::kNone, AlignmentType::kSe3, AlignmentType::kSim3}) {
    const Result<AlignmentType> parsed = ParseAlignmentTypeName(AlignmentTypeName(type));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, type);
  }
  EXPECT_FALSE(ParseAlignmentTypeName("SE3x").ok());
}

}  // namespace
}  // namespace vloc
