#include "vloc/optim/reprojection_costs.h"

#include <gtest/gtest.h>

#include <memory>

#include "vloc/optim/optim_test_util.h"

namespace vloc::optim {
namespace {

// Central differences of `cost` with respect to the tangent of block `block` (a pose block when
// its size is 7, a point otherwise), compared with the analytic Jacobian.
void ExpectJacobianMatchesNumeric(const ceres::CostFunction& cost,
                                  std::vector<std::vector<double>> blocks, size_t block) {
  const int rows = cost.num_residuals();
  const int size = cost.parameter_block_sizes()[block];
  const int tangent = size == kPoseSize ? 6 : size;
  std::vector<const double*> parameters;
  for (const auto& b : blocks) parameters.push_back(b.data());
  std::vector<std::vector<double>> jacobian_storage;
  std::vector<double*> jacobians;
  for (size_t b = 0; b < blocks.size(); ++b) {
    jacobian_storage.emplace_back(static_cast<size_t>(rows * cost.parameter_block_sizes()[b]));
    jacobians.push_back(jacobian_storage.back().data());
  }
  std::vector<double> residual(static_cast<size_t>(rows));
  ASSERT_TRUE(cost.Evaluate(parameters.data(), residual.data(), jacobians.data()));

  const Se3LeftManifold manifold;
  constexpr double kStep = 1e-6;
  for (int t = 0; t < tangent; ++t) {
    std::vector<double> plus = blocks[block];
    std::vector<double> minus = blocks[block];
    if (size == kPoseSize) {
      double delta[6] = {0, 0, 0, 0, 0, 0};
      delta[t] = kStep;
      manifold.Plus(blocks[block].data(), delta, plus.data());
      delta[t] = -kStep;
      manifold.Plus(blocks[block].data(), delta, minus.data());
    } else {
      plus[static_cast<size_t>(t)] += kStep;
      minus[static_cast<size_t>(t)] -= kStep;
    }
    std::vector<double> r_plus(static_cast<size_t>(rows));
    std::vector<double> r_minus(static_cast<size_t>(rows));
    parameters[block] = plus.data();
    ASSERT_TRUE(cost.Evaluate(parameters.data(), r_plus.data(), nullptr));
    parameters[block] = minus.data();
    ASSERT_TRUE(cost.Evaluate(parameters.data(), r_minus.data(), nullptr));
    parameters[block] = blocks[block].data();
    for (int r = 0; r < rows; ++r) {
      const double numeric =
          (r_plus[static_cast<size_t>(r)] - r_minus[static_cast<size_t>(r)]) / (2 * kStep);
      const double analytic = jacobian_storage[block][static_cast<size_t>(r * size + t)];
      EXPECT_NEAR(analytic, numeric, 1e-4 * (1.0 + std::abs(numeric)))
          << "block " << block << " row " << r << " column " << t;
    }
  }
}

std::vector<double> Block(const Rigid3d& pose) {
  const PoseBlock b = ToPoseBlock(pose);
  return {b.begin(), b.end()};
}

TEST(ReprojectionCost, JacobiansMatchNumericMonoAndStereo) {
  std::mt19937 rng(1);
  const PinholeIntrinsics k = test::TestIntrinsics();
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3d cam_from_world = test::Perturb(Rigid3d::Identity(), 0.3, 0.2, rng);
    const Eigen::Vector3d point = test::PointsInFront(1, rng)[0];
    for (bool stereo : {false, true}) {
      const PixelObservation o = test::Observe(k, cam_from_world * point, 2.0, stereo, rng);
      std::unique_ptr<ceres::CostFunction> cost(ReprojectionCost::Create(k, o));
      const std::vector<std::vector<double>> blocks = {Block(cam_from_world),
                                                       {point.x(), point.y(), point.z()}};
      ExpectJacobianMatchesNumeric(*cost, blocks, 0);
      ExpectJacobianMatchesNumeric(*cost, blocks, 1);
    }
  }
}

TEST(PoseReprojectionCost, AgreesWithReprojectionCost) {
  std::mt19937 rng(3);
  const PinholeIntrinsics k = test::TestIntrinsics();
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3d cam_from_world = test::Perturb(Rigid3d::Identity(), 0.3, 0.2, rng);
    const Eigen::Vector3d point = test::PointsInFront(1, rng)[0];
    const PixelObservation o = test::Observe(k, cam_from_world * point, 2.0, trial % 2 == 0, rng);
    std::unique_ptr<ceres::CostFunction> pose_only(PoseReprojectionCost::Create(k, o, point));
    std::unique_ptr<ceres::CostFunction> full(ReprojectionCost::Create(k, o));
    const std::vector<double> pose = Block(cam_from_world);
    ExpectJacobianMatchesNumeric(*pose_only, {pose}, 0);
    const double* pose_parameters[1] = {pose.data()};
    const double* full_parameters[2] = {pose.data(), point.data()};
    double r_pose[3] = {0, 0, 0};
    double r_full[3] = {0, 0, 0};
    ASSERT_TRUE(pose_only->Evaluate(pose_parameters, r_pose, nullptr));
    ASSERT_TRUE(full->Evaluate(full_parameters, r_full, nullptr));
    for (int r = 0; r < o.residual_size(); ++r) EXPECT_DOUBLE_EQ(r_pose[r], r_full[r]);
  }
}

TEST(MapReprojectionCost, JacobiansMatchNumeric) {
  std::mt19937 rng(2);
  const PinholeIntrinsics k = test::TestIntrinsics();
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3d cam_from_odom = test::Perturb(Rigid3d::Identity(), 0.3, 0.1, rng);
    const Rigid3d odom_from_map = test::Perturb(Rigid3d::Identity(), 0.3, 0.1, rng);
    const Eigen::Vector3d point_in_map = test::PointsInFront(1, rng)[0];
    const PixelObservation o =
        test::Observe(k, cam_from_odom * (odom_from_map * point_in_map), 1.0, trial % 2 == 0, rng);
    std::unique_ptr<ceres::CostFunction> cost(MapReprojectionCost::Create(k, o, point_in_map));
    const std::vector<std::vector<double>> blocks = {Block(cam_from_odom), Block(odom_from_map)};
    ExpectJacobianMatchesNumeric(*cost, blocks, 0);
    ExpectJacobianMatchesNumeric(*cost, blocks, 1);
  }
}

TEST(ReprojectionCost, PointBehindCameraFailsEvaluation) {
  const PinholeIntrinsics k = test::TestIntrinsics();
  PixelObservation o;
  std::unique_ptr<ceres::CostFunction> cost(ReprojectionCost::Create(k, o));
  const std::vector<double> pose = Block(Rigid3d::Identity());
  const double point[3] = {0, 0, -1};
  const double* parameters[2] = {pose.data(), point};
  double residual[2];
  EXPECT_FALSE(cost->Evaluate(parameters, residual, nullptr));
  EXPECT_TRUE(std::isinf(ChiSquare(k, o, Eigen::Vector3d(0, 0, -1))));
}

}  // namespace
}  // namespace vloc::optim
