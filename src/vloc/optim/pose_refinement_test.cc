#include "vloc/optim/pose_refinement.h"

#include <gtest/gtest.h>

#include "vloc/optim/optim_test_util.h"

namespace vloc::optim {
namespace {

struct Scene {
  Rigid3d cam_from_world;
  std::vector<PoseCorrespondence> correspondences;
  std::vector<char> is_outlier;
};

Scene MakeScene(int seed, int num_points, double outlier_fraction, bool stereo) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  Scene scene;
  scene.cam_from_world = test::Perturb(Rigid3d::Identity(), 0.5, 0.1, rng);
  const PinholeIntrinsics k = test::TestIntrinsics();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Points are generated in front of the camera, then expressed in the world.
  const Rigid3d world_from_cam = scene.cam_from_world.Inverse();
  for (const Eigen::Vector3d& point_in_cam : test::PointsInFront(num_points, rng)) {
    PoseCorrespondence c;
    c.point_in_world = world_from_cam * point_in_cam;
    c.observation = test::Observe(k, point_in_cam, 1.0, stereo, rng);
    const bool outlier = unit(rng) < outlier_fraction;
    if (outlier) {
      const double v = 480 * unit(rng);  // v first, as gcc drew them (testing/random.h)
      c.observation.pixel = Eigen::Vector2d(640 * unit(rng), v);
      if (stereo) c.observation.right_u = c.observation.pixel.x() - 20 * unit(rng);
    }
    scene.correspondences.push_back(c);
    scene.is_outlier.push_back(outlier ? 1 : 0);
  }
  return scene;
}

class PoseRefinementTest : public ::testing::TestWithParam<bool> {};

TEST_P(PoseRefinementTest, RecoversPoseAndRejectsOutliers) {
  const bool stereo = GetParam();
  for (int seed = 0; seed < 10; ++seed) {
    const Scene scene = MakeScene(seed, 300, 0.3, stereo);
    std::mt19937 rng(static_cast<unsigned>(100 + seed));
    const Rigid3d initial = test::Perturb(scene.cam_from_world, 0.05, 0.03, rng);
    const PoseRefinementResult result =
        RefinePose(test::TestIntrinsics(), scene.correspondences, initial);
    ASSERT_TRUE(result.success);
    const Rigid3d error = result.cam_from_world * scene.cam_from_world.Inverse();
    EXPECT_LT(error.translation.norm(), 0.02) << "seed " << seed;
    EXPECT_LT(error.RotationAngle(), 0.2 * M_PI / 180) << "seed " << seed;
    int missed_outliers = 0;
    int rejected_inliers = 0;
    int inliers = 0;
    for (size_t i = 0; i < scene.is_outlier.size(); ++i) {
      if (scene.is_outlier[i]) {
        missed_outliers += result.inliers[i];
      } else {
        ++inliers;
        rejected_inliers += 1 - result.inliers[i];
      }
    }
    // A random pixel can land within 2.4 px of the truth by chance: allow a few.
    EXPECT_LE(missed_outliers, 3) << "seed " << seed;
    EXPECT_LT(rejected_inliers, 0.1 * inliers) << "seed " << seed;
    EXPECT_LT(result.inlier_rms_px, 1.05);  // unit noise per coordinate
  }
}

INSTANTIATE_TEST_SUITE_P(MonoAndStereo, PoseRefinementTest, ::testing::Values(false, true));

TEST(PoseRefinement, PointBehindTheInitialCameraDoesNotSpoilTheSolve) {
  Scene scene = MakeScene(4, 200, 0.0, true);
  std::mt19937 rng(9);
  const Rigid3d initial = test::Perturb(scene.cam_from_world, 0.05, 0.02, rng);
  // A (wrong) association with a point 5 m behind the camera.
  PoseCorrespondence behind = scene.correspondences[0];
  behind.point_in_world = scene.cam_from_world.Inverse() * Eigen::Vector3d(0.2, 0.1, -5.0);
  scene.correspondences.push_back(behind);
  const PoseRefinementResult result =
      RefinePose(test::TestIntrinsics(), scene.correspondences, initial);
  ASSERT_TRUE(result.success);
  EXPECT_FALSE(result.inliers.back());
  const Rigid3d error = result.cam_from_world * scene.cam_from_world.Inverse();
  EXPECT_LT(error.translation.norm(), 0.02);
}

TEST(PoseRefinement, TooFewCorrespondencesIsNotASuccess) {
  const Scene scene = MakeScene(3, 5, 0.0, false);
  const PoseRefinementResult result =
      RefinePose(test::TestIntrinsics(), scene.correspondences, scene.cam_from_world);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.num_inliers, 5);
  EXPECT_FALSE(RefinePose(test::TestIntrinsics(), {}, Rigid3d()).success);
}

// The information sum J^T J with J by central differences of the whitened residuals over the
// left perturbation, against the analytic covariance.
TEST(PoseCovariance, InvertsTheNumericInformationAndScalesWithTheSigma) {
  for (const bool stereo : {false, true}) {
    const Scene scene = MakeScene(4, 40, 0.0, stereo);
    const PinholeIntrinsics k = test::TestIntrinsics();
    Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
    for (const PoseCorrespondence& c : scene.correspondences) {
      const int rows = c.observation.residual_size();
      Eigen::Matrix<double, 3, 6> j = Eigen::Matrix<double, 3, 6>::Zero();
      for (int d = 0; d < 6; ++d) {
        Vector6d delta = Vector6d::Zero();
        delta[d] = 1e-6;
        double plus[3] = {0, 0, 0}, minus[3] = {0, 0, 0};
        ASSERT_TRUE(ProjectionResidual(k, c.observation, Rigid3d::Exp(delta) * scene.cam_from_world * c.point_in_world,
                                       plus, nullptr));
        ASSERT_TRUE(ProjectionResidual(k, c.observation, Rigid3d::Exp(-delta) * scene.cam_from_world * c.point_in_world,
                                       minus, nullptr));
        for (int r = 0; r < rows; ++r) j(r, d) = (plus[r] - minus[r]) / 2e-6;
      }
      information += j.topRows(rows).transpose() * j.topRows(rows);
    }
    const Eigen::Matrix<double, 6, 6> covariance = PoseCovariance(k, scene.correspondences, scene.cam_from_world);
    EXPECT_LT((covariance * information - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-4) << stereo;
    std::vector<PoseCorrespondence> doubled = scene.correspondences;
    for (PoseCorrespondence& c : doubled) c.observation.sigma_px *= 2;
    EXPECT_LT((PoseCovariance(k, doubled, scene.cam_from_world) - 4 * covariance).norm(), 1e-6 * covariance.norm());
  }
}

TEST(PoseRefinementOptions, Validate) {
  PoseRefinementOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.num_rounds = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = PoseRefinementOptions();
  options.function_tolerance = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  options.function_tolerance = 1.0;
  EXPECT_FALSE(options.Validate().ok());
}

// The default (looser) stopping tolerance and the early end of the robust rounds give the pose
// of a solve run to tight convergence through every round, to well below the noise.
TEST(PoseRefinement, EarlyStopsAgreeWithFullConvergence) {
  for (const bool stereo : {false, true}) {
    const Scene scene = MakeScene(7, 250, 0.2, stereo);
    std::mt19937 rng(77);
    const Rigid3d initial = test::Perturb(scene.cam_from_world, 0.05, 0.03, rng);
    PoseRefinementOptions tight;
    tight.function_tolerance = 1e-12;
    tight.iterations_per_round = 50;
    const PoseRefinementResult fast =
        RefinePose(test::TestIntrinsics(), scene.correspondences, initial);
    const PoseRefinementResult full =
        RefinePose(test::TestIntrinsics(), scene.correspondences, initial, tight);
    ASSERT_TRUE(fast.success && full.success);
    const Rigid3d difference = fast.cam_from_world * full.cam_from_world.Inverse();
    EXPECT_LT(difference.translation.norm(), 1e-4) << "stereo " << stereo;
    EXPECT_LT(difference.RotationAngle(), 1e-4) << "stereo " << stereo;
    EXPECT_EQ(fast.num_inliers, full.num_inliers) << "stereo " << stereo;
  }
}

// A rolling-shutter camera turning at 1.5 rad/s about y (and a little about x and z), rows read
// top to bottom in 20 ms: each point is seen by the camera of its own row's time.
struct RollingShutterScene {
  Rigid3d cam_from_world;
  Eigen::Vector3d angular_velocity;
  std::vector<PoseCorrespondence> correspondences;
};

RollingShutterScene MakeRollingShutterScene(int seed, bool stereo) {
  constexpr double kReadoutS = 0.020;
  constexpr double kHeight = 480;
  std::mt19937 rng(static_cast<unsigned>(seed));
  RollingShutterScene scene;
  scene.cam_from_world = test::Perturb(Rigid3d::Identity(), 0.5, 0.1, rng);
  scene.angular_velocity = Eigen::Vector3d(0.3, 1.5, -0.2);
  const PinholeIntrinsics k = test::TestIntrinsics();
  const Rigid3d world_from_cam = scene.cam_from_world.Inverse();
  for (const Eigen::Vector3d& pc : test::PointsInFront(300, rng)) {
    // The row and the camera of its time depend on each other: a few fixed-point steps.
    double tau = 0.0;
    Eigen::Vector3d seen = pc;
    for (int step = 0; step < 5; ++step) {
      seen = ExpSO3(tau * scene.angular_velocity) * pc;
      tau = k.fy * seen.y() / seen.z() * kReadoutS / kHeight;  // (v - cy) * readout / height
    }
    PoseCorrespondence c;
    c.point_in_world = world_from_cam * pc;
    c.observation = test::Observe(k, seen, 0.5, stereo, rng);
    if (!test::InImage(c.observation)) continue;
    c.row_time_s = (c.observation.pixel.y() - k.cy) * kReadoutS / kHeight;
    scene.correspondences.push_back(c);
  }
  return scene;
}

TEST(PoseRefinement, RollingShutterRecoversPoseAndAngularVelocity) {
  for (const bool stereo : {false, true}) {
    for (int seed = 0; seed < 5; ++seed) {
      const RollingShutterScene scene = MakeRollingShutterScene(seed, stereo);
      std::mt19937 rng(static_cast<unsigned>(50 + seed));
      const Rigid3d initial = test::Perturb(scene.cam_from_world, 0.05, 0.03, rng);
      // The prior is 0.3 rad/s off the truth and loose: the image has to tell the rate.
      AngularVelocityPrior prior;
      prior.mean = scene.angular_velocity + Eigen::Vector3d(0.3, -0.3, 0.2);
      prior.sigma = 2.0;
      const PoseRefinementResult rolling = RefinePose(
          test::TestIntrinsics(), scene.correspondences, initial, PoseRefinementOptions(), &prior);
      const PoseRefinementResult global =
          RefinePose(test::TestIntrinsics(), scene.correspondences, initial);
      ASSERT_TRUE(rolling.success && global.success);
      const Rigid3d error = rolling.cam_from_world * scene.cam_from_world.Inverse();
      const Rigid3d global_error = global.cam_from_world * scene.cam_from_world.Inverse();
      const std::string where = "stereo " + std::to_string(stereo) + " seed " + std::to_string(seed);
      EXPECT_LT(error.translation.norm(), 0.01) << where;
      EXPECT_LT(error.RotationAngle(), 0.05 * M_PI / 180) << where;
      EXPECT_LT((rolling.angular_velocity - scene.angular_velocity).norm(), 0.1) << where;
      EXPECT_EQ(rolling.num_inliers, static_cast<int>(scene.correspondences.size())) << where;
      // The global-shutter model cannot explain the rows' different times.
      EXPECT_GT(global.inlier_rms_px, 1.5 * rolling.inlier_rms_px) << where;
      EXPECT_GT(global_error.translation.norm() + 10 * global_error.RotationAngle(),
                3 * (error.translation.norm() + 10 * error.RotationAngle())) << where;
      EXPECT_EQ(global.angular_velocity, Eigen::Vector3d::Zero()) << where;
    }
  }
}

}  // namespace
}  // namespace vloc::optim
