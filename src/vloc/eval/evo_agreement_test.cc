// Agreement with evo (v1.36.5) on the trajectories of evo's own test data, against the numbers
// that evo_ape / evo_rpe print (listed in the data folder's README, 6 decimals). Skipped when the
// shared data folder is absent.

#include <gtest/gtest.h>

#include <string>

#include "vloc/eval/ate.h"
#include "vloc/eval/rpe.h"
#include "vloc/testing/test_data.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

// evo prints 6 decimals: agreement to the printed precision.
constexpr double kPrinted = 5e-7;

// A minimal TUM reader ("t tx ty tz qx qy qz qw"), so that this test depends on eval only.
Trajectory ReadTum(const std::string& path) {
  Trajectory trajectory;
  const Result<std::vector<TextLine>> lines = ReadTextLines(path);
  EXPECT_TRUE(lines.ok()) << lines.status().ToString();
  if (!lines.ok()) return trajectory;
  for (const TextLine& line : *lines) {
    const std::vector<std::string> fields = SplitFields(line.text, " \t");
    EXPECT_EQ(fields.size(), 8u) << path << ":" << line.number;
    if (fields.size() != 8) continue;
    double v[8];
    for (int k = 0; k < 8; ++k) EXPECT_TRUE(ParseDouble(fields[k], &v[k])) << path << ":" << line.number;
    StampedPose pose;
    pose.timestamp_s = v[0];
    pose.world_from_cam = Rigid3d(Eigen::Quaterniond(v[7], v[4], v[5], v[6]),
                                  Eigen::Vector3d(v[1], v[2], v[3]));
    trajectory.push_back(pose);
  }
  return trajectory;
}

AteResult Ate(const Trajectory& gt, const Trajectory& est, AlignmentType alignment) {
  AteOptions options;
  options.alignment = alignment;
  Result<AteResult> ate = ComputeAte(gt, est, options);
  EXPECT_TRUE(ate.ok()) << ate.status().ToString();
  return std::move(ate).value();
}

TEST(EvoAgreement, Fr1XyzRgbdslamAte) {
  VLOC_DATA_OR_SKIP(gt_path, "trajectories/freiburg1_xyz-groundtruth.txt");
  VLOC_DATA_OR_SKIP(est_path, "trajectories/freiburg1_xyz-rgbdslam.txt");
  const Trajectory gt = ReadTum(gt_path);
  const Trajectory est = ReadTum(est_path);

  const AteResult se3 = Ate(gt, est, AlignmentType::kSe3);
  EXPECT_EQ(se3.errors.translation_stats.count, 785u);
  EXPECT_NEAR(se3.errors.translation_stats.rmse, 0.013470, kPrinted);
  EXPECT_NEAR(se3.errors.translation_stats.mean, 0.012024, kPrinted);
  EXPECT_NEAR(se3.errors.translation_stats.max, 0.034760, kPrinted);

  const AteResult none = Ate(gt, est, AlignmentType::kNone);
  EXPECT_EQ(none.errors.translation_stats.count, 785u);
  EXPECT_NEAR(none.errors.translation_stats.rmse, 0.020079, kPrinted);

  const AteResult sim3 = Ate(gt, est, AlignmentType::kSim3);
  EXPECT_NEAR(sim3.errors.translation_stats.rmse, 0.013389, kPrinted);

  // evo_ape -r angle_deg -a: RMSE of the rotation angle after the SE(3) alignment (the
  // unaligned rotation error is a different number, 0.7017 deg, so this checks the alignment's
  // rotation too).
  EXPECT_NEAR(se3.errors.rotation_stats.rmse, 2.057700, kPrinted);
  EXPECT_NEAR(sim3.errors.rotation_stats.rmse, 2.057700, kPrinted);
}

TEST(EvoAgreement, Fr1XyzRgbdslamRpe) {
  VLOC_DATA_OR_SKIP(gt_path, "trajectories/freiburg1_xyz-groundtruth.txt");
  VLOC_DATA_OR_SKIP(est_path, "trajectories/freiburg1_xyz-rgbdslam.txt");
  const Result<RpeResult> rpe = ComputeRpe(ReadTum(gt_path), ReadTum(est_path));
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  EXPECT_EQ(rpe->errors.translation_stats.count, 784u);
  EXPECT_NEAR(rpe->errors.translation_stats.rmse, 0.005764, kPrinted);
  EXPECT_NEAR(rpe->errors.translation_stats.mean, 0.004816, kPrinted);
  EXPECT_NEAR(rpe->errors.translation_stats.max, 0.020866, kPrinted);
  EXPECT_NEAR(rpe->errors.rotation_stats.rmse, 0.353613, kPrinted);
}

TEST(EvoAgreement, Fr2DeskOrbAte) {
  VLOC_DATA_OR_SKIP(gt_path, "trajectories/fr2_desk_groundtruth.txt");
  VLOC_DATA_OR_SKIP(est_path, "trajectories/fr2_desk_ORB.txt");
  const AteResult se3 = Ate(ReadTum(gt_path), ReadTum(est_path), AlignmentType::kSe3);
  EXPECT_EQ(se3.errors.translation_stats.count, 2174u);
  EXPECT_NEAR(se3.errors.translation_stats.rmse, 0.008119, kPrinted);
  EXPECT_NEAR(se3.errors.translation_stats.mean, 0.007492, kPrinted);
  EXPECT_NEAR(se3.errors.translation_stats.max, 0.024300, kPrinted);
}

}  // namespace
}  // namespace vloc
