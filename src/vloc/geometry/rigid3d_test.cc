#include "vloc/geometry/rigid3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "vloc/testing/random.h"

namespace vloc {
namespace {

constexpr double kPi = 3.14159265358979323846;

Rigid3d RandomRigid(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Quaterniond q = testing::DrawQuaternion(normal, rng);
  return {q.normalized(), testing::DrawVector<3>(normal, rng) * 3.0};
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

// The 4x4 matrix of the se(3) element [rho; phi]: [[phi^, rho], [0, 0]].
Eigen::Matrix4d Generator(const Vector6d& tangent) {
  Eigen::Matrix4d g = Eigen::Matrix4d::Zero();
  g.topLeftCorner<3, 3>() = Skew(tangent.tail<3>());
  g.topRightCorner<3, 1>() = tangent.head<3>();
  return g;
}

TEST(Rigid3d, ExpMatchesMatrixExponentialAtAllMagnitudes) {
  std::mt19937 rng(13);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Rotation angles from 1e-12 to 3, including both sides of the small-angle branches (1e-8 in
  // ExpSO3, 1e-5 in the Jacobians).
  std::uniform_real_distribution<double> log10_angle(-12.0, std::log10(3.0));
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d axis = testing::DrawVector<3>(normal, rng).normalized();
    double angle = std::pow(10.0, log10_angle(rng));
    if (i % 10 == 0) angle = 1e-5 * (1.0 + 0.2 * normal(rng));
    if (i % 10 == 1) angle = 1e-8 * (1.0 + 0.2 * normal(rng));
    Vector6d tangent;
    tangent << normal(rng), normal(rng), normal(rng), angle * axis;
    const Eigen::Matrix4d expected = Generator(tangent).exp();
    EXPECT_LT((Rigid3d::Exp(tangent).ToMatrix4() - expected).norm(), 1e-14 * expected.norm())
        << angle;
  }
}

TEST(Rigid3d, JacobianTimesInverseIsIdentity) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> log10_angle(-10.0, std::log10(3.1));
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d axis = testing::DrawVector<3>(normal, rng).normalized();
    const Eigen::Vector3d phi = std::pow(10.0, log10_angle(rng)) * axis;
    const Eigen::Matrix3d product = LeftJacobianSO3(phi) * InverseLeftJacobianSO3(phi);
    EXPECT_LT((product - Eigen::Matrix3d::Identity()).norm(), 1e-13);
  }
}

TEST(Rigid3d, ExpOfSmallTangentIsFirstOrder) {
  std::mt19937 rng(19);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    Vector6d tangent;
    for (int k = 0; k < 6; ++k) tangent(k) = normal(rng);
    tangent *= std::pow(10.0, -3.0 - 9.0 * (i % 10) / 10.0);  // |tangent| from ~1e-3 to ~1e-12
    const Eigen::Matrix4d first_order = Eigen::Matrix4d::Identity() + Generator(tangent);
    // The remainder is second order in the tangent.
    EXPECT_LT((Rigid3d::Exp(tangent).ToMatrix4() - first_order).norm(),
              tangent.squaredNorm() + 1e-15);
    const Vector6d back = Rigid3d::Exp(tangent).Log();
    EXPECT_LT((back - tangent).norm(), 1e-12 * tangent.norm() + 1e-20);
  }
}

TEST(Rigid3d, LogNearPi) {
  std::mt19937 rng(23);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d axis = testing::DrawVector<3>(normal, rng).normalized();
    const double angle = kPi - ((i % 10 == 0) ? 0.0 : std::pow(10.0, -1.0 - 9.0 * (i % 10) / 10.0));
    const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)),
                       testing::DrawVector<3>(normal, rng));
    const Vector6d tangent = pose.Log();
    EXPECT_NEAR(tangent.tail<3>().norm(), angle, 1e-9);
    EXPECT_NEAR(pose.RotationAngle(), angle, 1e-9);
    // The axis is recovered up to sign (at exactly pi, phi and -phi are the same rotation).
    EXPECT_NEAR(std::abs(tangent.tail<3>().normalized().dot(axis)), 1.0, 1e-9);
    EXPECT_LT((Rigid3d::Exp(tangent).ToMatrix4() - pose.ToMatrix4()).norm(), 1e-9);
  }
}

TEST(Rigid3d, FromMatrixRoundTrip) {
  std::mt19937 rng(29);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Rigid3d pose = RandomRigid(rng);
    const Rigid3d back = Rigid3d::FromMatrix(pose.ToMatrix());
    EXPECT_LT((back.ToMatrix4() - pose.ToMatrix4()).norm(), 1e-12);
    EXPECT_NEAR(back.rotation.norm(), 1.0, 1e-15);
    // A slightly non-orthogonal matrix (e.g. parsed from a file with 6 decimals) gives a rotation
    // within the same order of magnitude.
    Matrix3x4d noisy = pose.ToMatrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) noisy(r, c) += 1e-6 * normal(rng);
    }
    const Rigid3d projected = Rigid3d::FromMatrix(noisy);
    EXPECT_NEAR(projected.rotation.norm(), 1.0, 1e-15);
    EXPECT_LT(projected.rotation.angularDistance(pose.rotation), 1e-5);
  }
}

TEST(Rigid3d, InterpolateIgnoresQuaternionSign) {
  std::mt19937 rng(31);
  for (int i = 0; i < 300; ++i) {
    const Rigid3d a = RandomRigid(rng);
    const Rigid3d b = RandomRigid(rng);
    Rigid3d b_negated = b;
    b_negated.rotation.coeffs() *= -1.0;
    const double t = (i % 7) / 6.0;
    const Rigid3d expected = Interpolate(a, b, t);
    EXPECT_LT((Interpolate(a, b_negated, t).ToMatrix4() - expected.ToMatrix4()).norm(), 1e-12);
    // Slerp follows the shorter arc: the angle from a grows linearly in t.
    EXPECT_NEAR((a.Inverse() * expected).RotationAngle(), t * (a.Inverse() * b).RotationAngle(),
                1e-9);
  }
}

}  // namespace
}  // namespace vloc
