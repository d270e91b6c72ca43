#include "vloc/optim/bundle_adjustment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "vloc/optim/optim_test_util.h"
#include "vloc/testing/random.h"

namespace vloc::optim {
namespace {

// Five keyframes 0.4 m apart, moving sideways (good parallax), points 3..14 m ahead.
struct World {
  std::vector<Rigid3d> cam_from_odom;
  std::vector<Eigen::Vector3d> points_in_odom;
};

World MakeWorld(std::mt19937& rng, int num_points) {
  World world;
  for (int k = 0; k < 5; ++k) {
    const Rigid3d odom_from_cam(ExpSO3(Eigen::Vector3d(0, 0.02 * k, 0)),
                                Eigen::Vector3d(0.4 * k, 0, 0.1 * k));
    world.cam_from_odom.push_back(odom_from_cam.Inverse());
  }
  for (Eigen::Vector3d p : test::PointsInFront(num_points, rng)) {
    p.z() += 1.0;
    world.points_in_odom.push_back(p);
  }
  return world;
}

double TranslationError(const Rigid3d& a, const Rigid3d& b) {
  return (a.Inverse().translation - b.Inverse().translation).norm();
}

// Which observations carry a right-image coordinate.
enum class Stereo { kNone, kAll, kEveryOtherPoint };

// Observes every point of `world` from every keyframe with `noise_px` pixel noise, in keyframe
// then point order (the order of the random draws); with `in_image_only`, observations outside
// the image are dropped.
void ObserveAll(const World& world, double noise_px, Stereo stereo, bool in_image_only,
                std::mt19937& rng, BundleProblem* problem) {
  for (size_t kf = 0; kf < world.cam_from_odom.size(); ++kf) {
    for (size_t i = 0; i < world.points_in_odom.size(); ++i) {
      const bool with_right =
          stereo == Stereo::kAll || (stereo == Stereo::kEveryOtherPoint && i % 2 == 0);
      const Eigen::Vector3d point_in_cam = world.cam_from_odom[kf] * world.points_in_odom[i];
      const PixelObservation o =
          test::Observe(problem->intrinsics, point_in_cam, noise_px, with_right, rng);
      if (in_image_only && !test::InImage(o)) continue;
      problem->observations.push_back({static_cast<int>(kf), static_cast<int>(i), o});
    }
  }
}

// The largest camera-centre error of `cam_from_odom` against the world's keyframes.
double MaxTranslationError(const std::vector<Rigid3d>& cam_from_odom, const World& world) {
  double worst = 0.0;
  for (size_t kf = 0; kf < world.cam_from_odom.size(); ++kf) {
    worst = std::max(worst, TranslationError(cam_from_odom[kf], world.cam_from_odom[kf]));
  }
  return worst;
}

TEST(SolveBundle, RecoversFreeKeyframesAndPoints) {
  std::mt19937 rng(5);
  const World world = MakeWorld(rng, 300);
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  for (size_t i = 0; i < world.cam_from_odom.size(); ++i) {
    const bool fixed = i < 2;
    problem.keyframes.push_back(
        {fixed ? world.cam_from_odom[i] : test::Perturb(world.cam_from_odom[i], 0.03, 0.01, rng),
         fixed});
  }
  std::normal_distribution<double> n(0.0, 0.05);
  for (const Eigen::Vector3d& p : world.points_in_odom) {
    problem.points.push_back({p + testing::DrawVector<3>(n, rng), false});
  }
  ObserveAll(world, 0.5, Stereo::kEveryOtherPoint, /*in_image_only=*/true, rng, &problem);
  // A few gross outliers that the two-pass scheme must drop.
  for (int i = 0; i < 10; ++i) {
    BundleObservation bad = problem.observations[static_cast<size_t>(i * 37)];
    bad.observation.pixel += Eigen::Vector2d(40, -30);
    problem.observations.push_back(bad);
  }

  const BundleResult result = SolveBundle(problem);
  ASSERT_TRUE(result.success);
  EXPECT_LT(result.final_cost, result.initial_cost);
  for (size_t kf = 2; kf < world.cam_from_odom.size(); ++kf) {
    EXPECT_LT(TranslationError(result.cam_from_odom[kf], world.cam_from_odom[kf]), 0.005);
    EXPECT_LT((result.cam_from_odom[kf] * world.cam_from_odom[kf].Inverse()).RotationAngle(),
              0.001);
  }
  // The median point error must shrink well below the starting one.
  std::vector<double> before;
  std::vector<double> after;
  for (size_t i = 0; i < world.points_in_odom.size(); ++i) {
    before.push_back((problem.points[i].point_in_odom - world.points_in_odom[i]).norm());
    after.push_back((result.points_in_odom[i] - world.points_in_odom[i]).norm());
  }
  std::nth_element(before.begin(), before.begin() + 150, before.end());
  std::nth_element(after.begin(), after.begin() + 150, after.end());
  EXPECT_LT(after[150], 0.5 * before[150]);
  // At the optimum the inlier residuals are at the noise level (0.5 px per coordinate).
  int residuals = 0;
  for (size_t i = 0; i < problem.observations.size(); ++i) {
    if (result.observation_inliers[i])
      residuals += problem.observations[i].observation.residual_size();
  }
  EXPECT_LT(std::sqrt(2.0 * result.final_cost / residuals), 0.55);
  const size_t n_obs = result.observation_inliers.size();
  for (size_t i = n_obs - 10; i < n_obs; ++i) EXPECT_FALSE(result.observation_inliers[i]);
  EXPECT_GE(result.num_outliers, 10);
}

TEST(SolveBundle, PointBehindItsCameraAtTheStartIsAnOutlierNotAFailure) {
  std::mt19937 rng(8);
  const World world = MakeWorld(rng, 40);
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  for (size_t i = 0; i < world.cam_from_odom.size(); ++i) {
    problem.keyframes.push_back({world.cam_from_odom[i], i == 0});
  }
  for (const Eigen::Vector3d& p : world.points_in_odom) problem.points.push_back({p, false});
  ObserveAll(world, 0.3, Stereo::kAll, /*in_image_only=*/false, rng, &problem);
  // One extra point placed behind the keyframe that observes it.
  problem.points.push_back(
      {world.cam_from_odom[2].Inverse() * Eigen::Vector3d(0.0, 0.0, -3.0), false});
  problem.observations.push_back(
      {2, static_cast<int>(problem.points.size() - 1), problem.observations[0].observation});
  const BundleResult result = SolveBundle(problem);
  ASSERT_TRUE(result.success);
  EXPECT_FALSE(result.observation_inliers.back());
  for (size_t kf = 1; kf < world.cam_from_odom.size(); ++kf) {
    EXPECT_LT(TranslationError(result.cam_from_odom[kf], world.cam_from_odom[kf]), 0.02);
  }
}

// The residual summary is truncated at the chi-square bounds: an observation moved 40 px away is
// dropped as an outlier but still counts, at the bound, so dropping it does not lower the cost;
// the inliers' RMS is that of the 0.3 px noise.
TEST(SolveBundle, ResidualStatsCountOutliersAtTheBound) {
  std::mt19937 rng(9);
  const World world = MakeWorld(rng, 60);
  BundleProblem problem;
  problem.intrinsics = test::TestIntrinsics();
  for (size_t i = 0; i < world.cam_from_odom.size(); ++i) {
    problem.keyframes.push_back({world.cam_from_odom[i], i == 0});
  }
  for (const Eigen::Vector3d& p : world.points_in_odom) problem.points.push_back({p, false});
  ObserveAll(world, 0.3, Stereo::kNone, /*in_image_only=*/false, rng, &problem);
  const BundleOptions options;
  const BundleResidualStats clean = SolveBundle(problem, options).residuals;
  EXPECT_EQ(clean.observations, static_cast<int64_t>(problem.observations.size()));
  EXPECT_EQ(clean.rows, 2 * clean.observations);
  EXPECT_EQ(clean.beyond_bound, 0);
  // Below the 0.3 px noise by the share of the fitted parameters (204 of 600 rows).
  EXPECT_GT(clean.RmsPx(), 0.2);
  EXPECT_LT(clean.RmsPx(), 0.3);

  problem.observations[7].observation.pixel.x() += 40.0;
  const BundleResult result = SolveBundle(problem, options);
  EXPECT_FALSE(result.observation_inliers[7]);
  const BundleResidualStats& with_outlier = result.residuals;
  EXPECT_EQ(with_outlier.observations, clean.observations);
  EXPECT_EQ(with_outlier.beyond_bound, 1);
  EXPECT_NEAR(with_outlier.truncated_chi2 - clean.truncated_chi2, options.chi2_mono, 1.0);

  BundleResidualStats sum = clean;
  sum.Add(with_outlier);
  EXPECT_EQ(sum.observations, 2 * clean.observations);
  EXPECT_DOUBLE_EQ(sum.truncated_chi2, clean.truncated_chi2 + with_outlier.truncated_chi2);
  EXPECT_EQ(BundleResidualStats{}.RmsPx(), 0.0);
}

// A raised abort flag (a newer keyframe waits) stops the solve after one iteration: the result
// is usable and flagged, and it has moved less than the full solve.
TEST(SolveBundle, AbortFlagStopsEarlyWithAUsableResult) {
  std::mt19937 rng(9);
  const World world = MakeWorld(rng, 40);
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  for (size_t i = 0; i < world.cam_from_odom.size(); ++i) {
    const Rigid3d start =
        i == 0 ? world.cam_from_odom[i] : test::Perturb(world.cam_from_odom[i], 0.05, 0.01, rng);
    problem.keyframes.push_back({start, i == 0});
  }
  for (const Eigen::Vector3d& p : world.points_in_odom) problem.points.push_back({p, false});
  ObserveAll(world, 0.3, Stereo::kAll, /*in_image_only=*/false, rng, &problem);
  const BundleResult full = SolveBundle(problem);
  std::atomic<bool> abort{true};
  BundleOptions options;
  options.abort = &abort;
  const BundleResult stopped = SolveBundle(problem, options);
  ASSERT_TRUE(full.success);
  ASSERT_TRUE(stopped.success);
  EXPECT_FALSE(full.aborted);
  EXPECT_TRUE(stopped.aborted);
  EXPECT_GT(stopped.final_cost + stopped.initial_cost, 0.0);
  double full_error = 0.0;
  double stopped_error = 0.0;
  for (size_t kf = 1; kf < world.cam_from_odom.size(); ++kf) {
    full_error += TranslationError(full.cam_from_odom[kf], world.cam_from_odom[kf]);
    stopped_error += TranslationError(stopped.cam_from_odom[kf], world.cam_from_odom[kf]);
  }
  EXPECT_LT(full_error, stopped_error) << "the aborted solve ran fewer iterations";
}

TEST(SolveBundle, AllKeyframesFixedRefinesPointsOnly) {
  std::mt19937 rng(6);
  const World world = MakeWorld(rng, 50);
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  for (const Rigid3d& pose : world.cam_from_odom) problem.keyframes.push_back({pose, true});
  for (const Eigen::Vector3d& p : world.points_in_odom) {
    problem.points.push_back({p + Eigen::Vector3d(0.2, -0.1, 0.3), false});
  }
  ObserveAll(world, 0.0, Stereo::kNone, /*in_image_only=*/false, rng, &problem);
  BundleOptions options;
  options.robust_iterations = 10;
  const BundleResult result = SolveBundle(problem, options);
  ASSERT_TRUE(result.success);
  for (size_t kf = 0; kf < world.cam_from_odom.size(); ++kf) {
    EXPECT_LT(TranslationError(result.cam_from_odom[kf], world.cam_from_odom[kf]), 1e-12);
  }
  for (size_t i = 0; i < world.points_in_odom.size(); ++i) {
    EXPECT_LT((result.points_in_odom[i] - world.points_in_odom[i]).norm(), 1e-4) << i;
  }
}

// The prior-map term: keyframes that drifted in odom, map points observed from them. The BA must
// recover odom_from_map and correct the free keyframes too.
TEST(SolveBundle, PriorMapTermRecoversDriftTransform) {
  std::mt19937 rng(7);
  const World world = MakeWorld(rng, 200);
  const PinholeIntrinsics k = test::TestIntrinsics();
  const Rigid3d odom_from_map(ExpSO3(Eigen::Vector3d(0.01, 0.05, -0.02)),
                              Eigen::Vector3d(0.4, -0.1, 0.25));
  const Rigid3d map_from_odom = odom_from_map.Inverse();

  BundleProblem problem;
  problem.intrinsics = k;
  for (size_t i = 0; i < world.cam_from_odom.size(); ++i) {
    const bool fixed = i == 0;
    problem.keyframes.push_back(
        {fixed ? world.cam_from_odom[i] : test::Perturb(world.cam_from_odom[i], 0.05, 0.01, rng),
         fixed});
  }
  for (const Eigen::Vector3d& p : world.points_in_odom) problem.points.push_back({p, false});
  for (size_t kf = 0; kf < world.cam_from_odom.size(); ++kf) {
    for (size_t i = 0; i < world.points_in_odom.size(); ++i) {
      const Eigen::Vector3d p = world.cam_from_odom[kf] * world.points_in_odom[i];
      const PixelObservation o = test::Observe(k, p, 0.5, true, rng);
      if (!test::InImage(o)) continue;
      problem.observations.push_back({static_cast<int>(kf), static_cast<int>(i), o});
      // The same physical point also exists in the prior map, seen with a learned feature.
      if (i % 3 == 0) {
        MapObservation m;
        m.keyframe = static_cast<int>(kf);
        m.point_in_map = map_from_odom * world.points_in_odom[i];
        m.observation = test::Observe(k, p, 1.0, false, rng);
        problem.map_observations.push_back(m);
      }
    }
  }
  problem.odom_from_map = test::Perturb(odom_from_map, 0.1, 0.03, rng);

  BundleOptions options;
  options.prior_sigma_translation_m = 1.0;  // weak: the data decide
  options.prior_sigma_rotation_rad = 0.5;
  const BundleResult result = SolveBundle(problem, options);
  ASSERT_TRUE(result.success);
  ASSERT_TRUE(result.odom_from_map.has_value());
  const Rigid3d error = *result.odom_from_map * odom_from_map.Inverse();
  EXPECT_LT(error.translation.norm(), 0.01);
  EXPECT_LT(error.RotationAngle(), 0.002);
  for (size_t kf = 1; kf < world.cam_from_odom.size(); ++kf) {
    EXPECT_LT(TranslationError(result.cam_from_odom[kf], world.cam_from_odom[kf]), 0.01);
  }
}

// The difference the hierarchical BA makes (DESIGN.md): keyframes with planted pose errors that
// their own ORB evidence cannot see (here: none but a weak prior at the planted pose, as for
// keyframes whose points do not reach the window), all seen by the prior map. The joint solve
// corrects them through the map term and recovers odom_from_map; with the map term reaching
// odom_from_map alone (the paper's code) they keep their errors.
TEST(SolveBundle, MapEvidenceMovesTheKeyframesOnlyInTheJointSolve) {
  std::mt19937 rng(17);
  const World world = MakeWorld(rng, 250);
  const PinholeIntrinsics k = test::TestIntrinsics();
  const Rigid3d odom_from_map(ExpSO3(Eigen::Vector3d(0.0, 0.03, 0.01)),
                              Eigen::Vector3d(-0.3, 0.05, 0.2));
  const Rigid3d map_from_odom = odom_from_map.Inverse();
  BundleProblem problem;
  problem.intrinsics = k;
  std::vector<Rigid3d> planted;
  for (size_t i = 0; i < world.cam_from_odom.size(); ++i) {
    const bool fixed = i == 0;
    planted.push_back(fixed ? world.cam_from_odom[i]
                            : test::Perturb(world.cam_from_odom[i], 0.08, 0.02, rng));
    problem.keyframes.push_back({planted.back(), fixed});
    if (!fixed) problem.pose_priors.push_back({static_cast<int>(i), planted.back(), 0.5, 0.5});
  }
  for (size_t kf = 0; kf < planted.size(); ++kf) {
    for (size_t i = 0; i < world.points_in_odom.size(); ++i) {
      const Eigen::Vector3d p = world.cam_from_odom[kf] * world.points_in_odom[i];
      const PixelObservation m = test::Observe(k, p, 0.5, false, rng);
      if (!test::InImage(m)) continue;
      problem.map_observations.push_back(
          {static_cast<int>(kf), map_from_odom * world.points_in_odom[i], m});
    }
  }
  problem.odom_from_map = test::Perturb(odom_from_map, 0.05, 0.01, rng);
  ASSERT_GT(MaxTranslationError(planted, world), 0.08);

  BundleOptions options;
  const BundleResult joint = SolveBundle(problem, options);
  ASSERT_TRUE(joint.success);
  EXPECT_LT(MaxTranslationError(joint.cam_from_odom, world), 0.01);
  const Rigid3d joint_error = *joint.odom_from_map * odom_from_map.Inverse();
  EXPECT_LT(joint_error.translation.norm(), 0.01);
  EXPECT_LT(joint_error.RotationAngle(), 0.002);

  options.map_term_moves_keyframes = false;
  const BundleResult map_only = SolveBundle(problem, options);
  ASSERT_TRUE(map_only.success);
  for (size_t kf = 0; kf < planted.size(); ++kf) {
    EXPECT_LT(TranslationError(map_only.cam_from_odom[kf], planted[kf]), 1e-9) << kf;
  }
  EXPECT_GT(MaxTranslationError(map_only.cam_from_odom, world), 0.08);
}

// The prior on odom_from_map is isotropic where the window is (prior_anchor_from_odom), not at
// the odom origin: 200 m from the origin, a 3 degree turn of odom_from_map about the window costs
// the prior the turn alone; at the origin it would also cost the 10 m it moves things there.
TEST(SolveBundle, OdomFromMapPriorIsMeasuredAtTheAnchor) {
  std::mt19937 rng(23);
  const World near = MakeWorld(rng, 200);
  const Rigid3d far_from_near(Eigen::Quaterniond::Identity(), Eigen::Vector3d(200, 0, 0));
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  std::vector<Rigid3d> cam_from_odom;
  for (const Rigid3d& pose : near.cam_from_odom) {
    cam_from_odom.push_back(pose * far_from_near.Inverse());
    problem.keyframes.push_back({cam_from_odom.back(), true});
  }
  const Rigid3d start(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 0));
  // The truth: `start` turned by 3 degrees about the last keyframe's camera.
  const Rigid3d& anchor = cam_from_odom.back();
  const Rigid3d turn(ExpSO3(Eigen::Vector3d(0, 3 * M_PI / 180, 0)), Eigen::Vector3d::Zero());
  const Rigid3d odom_from_map = anchor.Inverse() * turn * anchor * start;
  for (size_t kf = 0; kf < cam_from_odom.size(); ++kf) {
    for (const Eigen::Vector3d& p_near : near.points_in_odom) {
      const Eigen::Vector3d point_in_odom = far_from_near * p_near;
      const Eigen::Vector3d in_cam = cam_from_odom[kf] * point_in_odom;
      const PixelObservation m = test::Observe(k, in_cam, 0.5, false, rng);
      if (!test::InImage(m) || in_cam.z() < 0.5) continue;
      problem.map_observations.push_back(
          {static_cast<int>(kf), odom_from_map.Inverse() * point_in_odom, m});
    }
  }
  problem.odom_from_map = start;
  BundleOptions options;
  options.prior_sigma_translation_m = 0.05;  // tight, so that where it is measured matters
  options.prior_sigma_rotation_rad = 0.1;
  auto error_at_window = [&](const BundleResult& result) {
    return ((anchor * *result.odom_from_map) * (anchor * odom_from_map).Inverse()).Log().norm();
  };
  problem.prior_anchor_from_odom = anchor;
  const BundleResult at_anchor = SolveBundle(problem, options);
  ASSERT_TRUE(at_anchor.success);
  EXPECT_LT(error_at_window(at_anchor), 0.01);
  problem.prior_anchor_from_odom = Rigid3d();
  const BundleResult at_origin = SolveBundle(problem, options);
  ASSERT_TRUE(at_origin.success);
  EXPECT_GT(error_at_window(at_origin), 0.05);
}

// Pose priors: every keyframe and point free (no fixed keyframe: the problem has a 6-DOF gauge
// freedom). Priors at the true poses pull the perturbed poses back to them; without priors the
// solution stays wherever the gauge drifted from the perturbed start.
BundleProblem GaugeFreeProblem(const World& world, std::mt19937& rng) {
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  const Rigid3d common = Rigid3d::Exp((Vector6d() << 0.1, -0.05, 0.08, 0.02, -0.01, 0.015).finished());
  for (const Rigid3d& pose : world.cam_from_odom) {
    problem.keyframes.push_back({test::Perturb(pose * common, 0.01, 0.002, rng), false});
  }
  for (const Eigen::Vector3d& p : world.points_in_odom) problem.points.push_back({p, false});
  ObserveAll(world, 0.3, Stereo::kEveryOtherPoint, /*in_image_only=*/true, rng, &problem);
  return problem;
}

TEST(SolveBundle, PosePriorsPullGaugeFreePosesBackAndWithoutThemTheyDrift) {
  std::mt19937 rng(11);
  const World world = MakeWorld(rng, 200);
  BundleProblem problem = GaugeFreeProblem(world, rng);
  std::vector<Rigid3d> start;
  for (const BundleKeyframe& keyframe : problem.keyframes) start.push_back(keyframe.cam_from_odom);
  ASSERT_GT(MaxTranslationError(start, world), 0.05);

  const BundleResult free = SolveBundle(problem);
  ASSERT_TRUE(free.success);
  EXPECT_GT(MaxTranslationError(free.cam_from_odom, world), 0.05);  // the common offset stays: nothing fixes the gauge

  for (size_t kf = 0; kf < world.cam_from_odom.size(); ++kf) {
    problem.pose_priors.push_back({static_cast<int>(kf), world.cam_from_odom[kf], 0.005, 0.01});
  }
  const BundleResult with_priors = SolveBundle(problem);
  ASSERT_TRUE(with_priors.success);
  EXPECT_LT(MaxTranslationError(with_priors.cam_from_odom, world), 0.01);
  for (size_t kf = 0; kf < world.cam_from_odom.size(); ++kf) {
    EXPECT_LT(with_priors.cam_from_odom[kf].rotation.angularDistance(world.cam_from_odom[kf].rotation), 0.005);
  }
}

TEST(SolveBundle, PosePriorAloneSetsThePoseAndIsIgnoredOnFixedKeyframes) {
  std::mt19937 rng(12);
  const World world = MakeWorld(rng, 50);
  const PinholeIntrinsics k = test::TestIntrinsics();
  BundleProblem problem;
  problem.intrinsics = k;
  problem.keyframes.push_back({world.cam_from_odom[0], true});
  problem.keyframes.push_back({test::Perturb(world.cam_from_odom[1], 0.2, 0.05, rng), false});
  for (const Eigen::Vector3d& p : world.points_in_odom) problem.points.push_back({p, true});
  // Observations only from the fixed keyframe; the free one is constrained by its prior alone.
  for (size_t i = 0; i < world.points_in_odom.size(); ++i) {
    problem.observations.push_back(
        {0, static_cast<int>(i), test::Observe(k, world.cam_from_odom[0] * world.points_in_odom[i], 0.0, false, rng)});
  }
  const Rigid3d far_away = Rigid3d::Exp((Vector6d() << 1, 1, 1, 0.3, 0.3, 0.3).finished());
  problem.pose_priors.push_back({0, far_away, 0.01, 0.01});  // fixed keyframe: ignored
  problem.pose_priors.push_back({1, world.cam_from_odom[1], 0.01, 0.01});
  const BundleResult result = SolveBundle(problem);
  ASSERT_TRUE(result.success);
  EXPECT_LT(TranslationError(result.cam_from_odom[0], world.cam_from_odom[0]), 1e-12);
  EXPECT_LT(TranslationError(result.cam_from_odom[1], world.cam_from_odom[1]), 1e-6);
  EXPECT_LT(result.cam_from_odom[1].rotation.angularDistance(world.cam_from_odom[1].rotation), 1e-6);
}

}  // namespace
}  // namespace vloc::optim
