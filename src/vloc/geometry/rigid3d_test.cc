#include "vloc/geometry/rigid3d.h"

#include <gtest/gtest.h>

#include <random>

namespace vloc {
namespace {

Rigid3d RandomRigid(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return {q.normalized(), Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 3.0};
}

TEST(Rigid3d, InverseComposesToIdentity) {
  std::mt19937 rng(7);
  for (int i = 0; i < 500; ++i) {
    const Rigid3d b_from_a = RandomRigid(rng);
    const Rigid3d identity = b_from_a.Inverse() * b_from_a;
    EXPECT_LT(identity.translation.norm(), 1e-12);
    EXPECT_LT(identity.RotationAngle(), 1e-7);
  }
}

TEST(Rigid3d, ExpLogRoundTrip) {
  std::mt19937 rng(11);
  for (int i = 0; i < 500; ++i) {
    const Rigid3d pose = RandomRigid(rng);
    const Rigid3d back = Rigid3d::Exp(pose.Log());
    EXPECT_LT((back.translation - pose.translation).norm(), 1e-9);
    EXPECT_LT(std::abs(back.rotation.dot(pose.rotation)) - 1.0, 1e-12);
    EXPECT_GT(std::abs(back.rotation.dot(pose.rotation)), 1.0 - 1e-12);
  }
}

TEST(Rigid3d, CompositionMatchesMatrices) {
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Rigid3d c_from_b = RandomRigid(rng);
    const Rigid3d b_from_a = RandomRigid(rng);
    const Eigen::Matrix4d expected = c_from_b.ToMatrix4() * b_from_a.ToMatrix4();
    EXPECT_LT(((c_from_b * b_from_a).ToMatrix4() - expected).norm(), 1e-10);
    const Eigen::Vector3d point(1.0, -2.0, 0.5);
    EXPECT_LT(((c_from_b * b_from_a) * point - c_from_b * (b_from_a * point)).norm(), 1e-10);
  }
}

TEST(Rigid3d, InterpolateEndsAndMiddle) {
  std::mt19937 rng(5);
  const Rigid3d a = RandomRigid(rng);
  const Rigid3d b = RandomRigid(rng);
  EXPECT_LT((Interpolate(a, b, 0.0).ToMatrix4() - a.ToMatrix4()).norm(), 1e-10);
  EXPECT_LT((Interpolate(a, b, 1.0).ToMatrix4() - b.ToMatrix4()).norm(), 1e-10);
  const Rigid3d middle = Interpolate(a, b, 0.5);
  EXPECT_NEAR((a.Inverse() * middle).RotationAngle(), (middle.Inverse() * b).RotationAngle(), 1e-9);
  EXPECT_LT((middle.translation - 0.5 * (a.translation + b.translation)).norm(), 1e-12);
}

}  // namespace
}  // namespace vloc
